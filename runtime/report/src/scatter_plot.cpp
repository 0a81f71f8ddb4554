// Scatter plots: groups of points, a deterministic jitter from a hash of (seed, group, index),
// and optional lines through each group's mean y per distinct x.
#include "tess/report/scatter_plot.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "frame.hpp"
#include "io.hpp"
#include "tess/base/seed.hpp"

namespace tess::report {
namespace {

using detail::fail;
using detail::P;

std::string group_name(const PointGroup& g, size_t i) {
  return g.name.empty() ? "group " + std::to_string(i) : "group '" + g.name + "'";
}

void check(const ScatterPlot& plot) {
  const std::string where = "scatter_plot";
  detail::check_frame(where, plot.frame);
  if (plot.groups.empty()) fail(where, "no point groups to draw");
  if (!std::isfinite(plot.jitter) || plot.jitter < 0) fail(where, "jitter must be finite and >= 0");
  for (size_t i = 0; i < plot.groups.size(); ++i) {
    const PointGroup& g = plot.groups[i];
    const std::string w = where + ": " + group_name(g, i);
    if (g.x.empty()) fail(w, "has no points");
    if (g.x.size() != g.y.size()) {
      fail(w, "x has " + std::to_string(g.x.size()) + " values but y has " +
                  std::to_string(g.y.size()));
    }
    detail::check_finite(w, "x", g.x, false);
    detail::check_finite(w, "y", g.y, false);
  }
}

}  // namespace

double jittered_x(const ScatterPlot& plot, int g, int i) {
  const double x = plot.groups.at(g).x.at(i);
  if (plot.jitter == 0) return x;
  const std::uint64_t h =
      base::splitmix64(plot.seed ^ base::splitmix64((std::uint64_t(g) << 32) | std::uint32_t(i)));
  const double u = double(h >> 11) * 0x1.0p-53;  // [0, 1)
  return x + plot.jitter * (2 * u - 1);
}

Axes scatter_plot(const ScatterPlot& plot, const std::string& path) {
  check(plot);
  double x_lo = INFINITY, x_hi = -INFINITY, y_lo = INFINITY, y_hi = -INFINITY;
  for (const PointGroup& g : plot.groups) {
    for (size_t k = 0; k < g.x.size(); ++k) {
      x_lo = std::min(x_lo, g.x[k]);
      x_hi = std::max(x_hi, g.x[k]);
      y_lo = std::min(y_lo, g.y[k]);
      y_hi = std::max(y_hi, g.y[k]);
    }
  }
  detail::Canvas cv(plot.frame.width, plot.frame.height);
  // Ticks from the data itself; the range then makes room for the jitter.
  detail::AxisSpec xs = detail::numeric_axis(x_lo, x_hi, {}, {}, plot.integer_x);
  const double room = plot.jitter + 0.04 * (xs.hi - xs.lo);
  xs.lo = std::min(xs.lo, x_lo - room);
  xs.hi = std::max(xs.hi, x_hi + room);
  const detail::AxisSpec ys =
      detail::numeric_axis(y_lo, y_hi, plot.frame.y_min, plot.frame.y_max, false);
  const Axes ax = detail::draw_frame(cv, plot.frame, xs, ys, true);

  std::vector<P> obstacles;
  std::vector<detail::LegendEntry> legend;
  for (size_t gi = 0; gi < plot.groups.size(); ++gi) {
    const PointGroup& g = plot.groups[gi];
    const Color c = g.color.value_or(palette(static_cast<int>(gi)));
    const detail::Marker m = detail::marker_for(static_cast<int>(gi));
    for (size_t k = 0; k < g.x.size(); ++k) {
      const P p{ax.px(jittered_x(plot, int(gi), int(k))), ax.py(g.y[k])};
      // A white ring keeps overlapping points apart.
      cv.marker(p, m, 5.6, colors::white, false);
      cv.marker(p, m, 4.2, c, false);
      obstacles.push_back(p);
    }
    if (!g.name.empty()) {
      legend.push_back({detail::LegendEntry::point, g.name, c, false, false, true, m});
    }
    if (plot.mean_line) {
      std::map<double, std::pair<double, int>> by_x;  // x -> (sum of y, count)
      for (size_t k = 0; k < g.x.size(); ++k) {
        by_x[g.x[k]].first += g.y[k];
        by_x[g.x[k]].second += 1;
      }
      std::vector<P> line;
      for (const auto& [x, sc] : by_x) line.push_back({ax.px(x), ax.py(sc.first / sc.second)});
      const Color dc = detail::darker(c, 0.7);
      cv.polyline(line, dc, 2.4);
      for (const P& p : line) cv.marker(p, detail::Marker::diamond, 3.2, dc, false);
      for (size_t k = 0; k + 1 < line.size(); ++k) {
        detail::sample_segment(line[k], line[k + 1], obstacles);
      }
      legend.push_back({detail::LegendEntry::line,
                        (g.name.empty() ? std::string("mean") : g.name + " mean"), dc, false, false,
                        true, detail::Marker::diamond});
    }
  }
  detail::draw_legend(cv, ax, legend, obstacles);
  cv.save_png(path);
  return ax;
}

}  // namespace tess::report
