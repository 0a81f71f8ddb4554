// Line plots of several series with optional error bars, categorical x labels and dashed
// reference series (published numbers drawn beside tessera's).
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "tess/report/axes.hpp"
#include "tess/report/color.hpp"

namespace tess::report {

struct Series {
  std::string name = {};               // legend entry; named in error messages
  std::vector<double> x = {}, y = {};  // y may be NaN: a missing point (the line breaks there)
  std::vector<double> err = {};        // empty, or one half-length (e.g. standard error) per point
  bool reference = false;              // dashed line and hollow markers
  std::optional<Color> color = {};     // else the palette colour of the series' index
};

struct LinePlot {
  Frame frame = {};
  std::vector<Series> series = {};
  // Categorical x: when not empty, x values are indices 0..n-1 into these labels
  // (e.g. "diag 4", "B=8", "orth 16", "full 64").
  std::vector<std::string> x_categories = {};
  bool markers = true;
  // Pixels between neighbouring series drawn at the same x, so their error bars stay apart
  // (series i moves by (i - (n-1)/2) * dodge).
  double dodge = 0;
};

// The horizontal pixel shift of series i (see LinePlot::dodge).
double series_offset(const LinePlot& plot, int i);

// Draws the plot into a PNG at `path` (written atomically) and returns the mapping it used.
// Throws std::invalid_argument naming the series and index of bad input.
Axes line_plot(const LinePlot& plot, const std::string& path);

}  // namespace tess::report
