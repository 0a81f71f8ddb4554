// Scatter plots of groups of points with an optional small deterministic jitter and a line
// through each group's mean y at each distinct x (e.g. seen-pair count vs OOD success).
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "tess/report/axes.hpp"
#include "tess/report/color.hpp"

namespace tess::report {

struct PointGroup {
  std::string name = {};
  std::vector<double> x = {}, y = {};  // finite
  std::optional<Color> color = {};
};

struct ScatterPlot {
  Frame frame = {};
  std::vector<PointGroup> groups = {};
  double jitter = 0;  // points move by up to +-jitter in x (data units), from `seed`
  std::uint64_t seed = 0;
  bool mean_line = false;  // per group: line through the mean y at each distinct x
  bool integer_x = false;  // x ticks at whole numbers only (counts)
};

// Returns the mapping; points are drawn at their jittered x (see jittered_x).
Axes scatter_plot(const ScatterPlot& plot, const std::string& path);

// The x a point of group g at index i is drawn at.
double jittered_x(const ScatterPlot& plot, int g, int i);

}  // namespace tess::report
