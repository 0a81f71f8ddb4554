// Heatmaps of values in a fixed range (per-tuple success in percent): labelled rows and columns,
// the value printed in each cell, NaN cells shown as "not evaluated", marked cells outlined.
#pragma once
#include <string>
#include <vector>

#include "tess/report/axes.hpp"
#include "tess/report/color.hpp"

namespace tess::report {

struct GridPlot {
  std::string title = {}, x_label = {}, y_label = {};
  int width = 800, height = 500;
  std::vector<std::string> rows = {}, cols = {};  // labels
  std::vector<std::vector<double>> values = {};   // rows x cols; NaN = not evaluated
  std::vector<std::vector<bool>> marked = {};     // empty or rows x cols
  std::string marked_label = "training tuple";    // legend entry of the outline
  double lo = 0, hi = 100;                        // colour scale; values must lie inside
  int decimals = 0;                               // of the printed values
  std::string scale_label = "success %";
};

struct GridLayout {
  int left = 0, top = 0;
  double cell_w = 0, cell_h = 0;
  int gap = 1;  // white pixels on each side of a cell (0 when cells are tiny)
  // The pixels of cell (r, c), gaps excluded.
  Rect cell(int r, int c) const;
  Rect colorbar = {};  // the gradient, lo at the bottom
};

GridLayout grid_plot(const GridPlot& plot, const std::string& path);

// The colour value v gets on the scale [lo, hi] (viridis).
Color scale_color(double v, double lo, double hi);

}  // namespace tess::report
