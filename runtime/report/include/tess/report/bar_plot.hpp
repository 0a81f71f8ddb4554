// Grouped bar plots: one group of bars per category, one bar per series, with optional error
// bars and reference markers (e.g. OOD success per CovK set, the paper's value beside it).
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "tess/report/axes.hpp"
#include "tess/report/color.hpp"

namespace tess::report {

struct BarSeries {
  std::string name = {};
  std::vector<double> values = {};     // one per category; NaN = no bar
  std::vector<double> err = {};        // empty or one per category
  std::vector<double> reference = {};  // empty or one per category (NaN = none): a marker line
  std::optional<Color> color = {};
};

struct BarPlot {
  Frame frame = {};
  std::vector<std::string> categories = {};
  std::vector<BarSeries> series = {};
  std::string reference_label = "paper";  // legend entry of the reference markers
  bool show_values = false;               // print each bar's value above it
};

struct BarLayout {
  Axes axes;             // x data coordinate: category c is centred at c
  double bar_width = 0;  // pixels
  // Pixel x of the centre of series s's bar in category c.
  double bar_center(int category, int series) const;
  int n_series = 0;
};

BarLayout bar_plot(const BarPlot& plot, const std::string& path);

}  // namespace tess::report
