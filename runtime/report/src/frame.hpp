// The parts of an x-y plot around the data: margins, grid, ticks, axis labels, title, legend.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "canvas.hpp"
#include "tess/report/axes.hpp"

namespace tess::report::detail {

struct AxisSpec {
  double lo = 0, hi = 1;  // data range shown
  std::vector<double> ticks;
  std::vector<std::string> labels;  // parallel to ticks
};

// Ticks at round numbers over the data range [lo, hi] (or the fixed range), padded a little
// at each end unless the end is a fixed value that bars start from.
AxisSpec numeric_axis(double lo, double hi, std::optional<double> fixed_lo,
                      std::optional<double> fixed_hi, bool integer, bool pad_lo = true,
                      bool pad_hi = true);
// Categories at 0..n-1, shown from -0.5 to n-0.5.
AxisSpec category_axis(const std::vector<std::string>& categories);

// Lays out the margins, draws title, grid, spines, ticks and labels; returns the data area.
Axes draw_frame(Canvas& canvas, const Frame& frame, const AxisSpec& x, const AxisSpec& y,
                bool vertical_grid);

struct LegendEntry {
  enum Kind { line, point, bar, mark } kind = line;
  std::string label;
  Color color;
  bool dashed = false, hollow = false, with_marker = true;
  Marker marker = Marker::circle;
};

// Draws the legend in the corner of the plot area that covers the fewest obstacle points.
void draw_legend(Canvas& canvas, const Axes& axes, const std::vector<LegendEntry>& entries,
                 const std::vector<P>& obstacles);

// Points every few pixels along a segment, for legend placement.
void sample_segment(P a, P b, std::vector<P>& out);

Color darker(Color c, double f);
Marker marker_for(int series);

}  // namespace tess::report::detail
