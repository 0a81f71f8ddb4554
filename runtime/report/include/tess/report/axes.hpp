// What every x-y plot shares: its size and texts, and the data-to-pixel mapping it was drawn
// with (returned so callers and tests can find where a value landed).
#pragma once
#include <optional>
#include <string>
#include <vector>

namespace tess::report {

struct Frame {
  std::string title = {}, x_label = {}, y_label = {};
  int width = 800, height = 500;  // pixels of the PNG
  std::optional<double> y_min = {},
                        y_max = {};  // fixed y range (e.g. 0 and 100), else from the data
};

// A pixel rectangle: columns x..x+w-1, rows y..y+h-1.
struct Rect {
  int x = 0, y = 0, w = 0, h = 0;
};

// Pixel coordinates: pixel (i, j) covers [i, i+1) x [j, j+1); y grows downward.
struct Axes {
  double x_lo = 0, x_hi = 1, y_lo = 0, y_hi = 1;  // data range of the plot area
  int left = 0, top = 0, right = 0, bottom = 0;   // plot area in pixels
  double px(double x) const { return left + (x - x_lo) / (x_hi - x_lo) * (right - left); }
  double py(double y) const { return bottom - (y - y_lo) / (y_hi - y_lo) * (bottom - top); }
};

// Round tick values covering [lo, hi]: steps of 1, 2, 2.5 or 5 times a power of ten, about
// `target` of them; whole-number steps only when `integer`. The first tick is <= lo and the
// last >= hi.
std::vector<double> nice_ticks(double lo, double hi, int target = 6, bool integer = false);

// A tick label: as many decimals as the step between ticks needs.
std::string tick_label(double value, double step);

}  // namespace tess::report
