// Line plots: series with error bars and markers, dashed reference series, numeric or
// categorical x.
#include "tess/report/line_plot.hpp"

#include <algorithm>
#include <cmath>

#include "frame.hpp"
#include "io.hpp"

namespace tess::report {
namespace {

using detail::fail;
using detail::P;

std::string series_name(const Series& s, size_t i) {
  return s.name.empty() ? "series " + std::to_string(i) : "series '" + s.name + "'";
}

void check(const LinePlot& plot) {
  const std::string where = "line_plot";
  detail::check_frame(where, plot.frame);
  if (plot.series.empty()) fail(where, "no series to draw");
  if (!std::isfinite(plot.dodge) || plot.dodge < 0 || plot.dodge > 40) {
    fail(where, "dodge must be in 0..40 pixels");
  }
  for (size_t i = 0; i < plot.series.size(); ++i) {
    const Series& s = plot.series[i];
    const std::string w = where + ": " + series_name(s, i);
    if (s.x.empty()) fail(w, "has no points");
    if (s.x.size() != s.y.size()) {
      fail(w, "x has " + std::to_string(s.x.size()) + " values but y has " +
                  std::to_string(s.y.size()));
    }
    if (!s.err.empty() && s.err.size() != s.y.size()) {
      fail(w, "err has " + std::to_string(s.err.size()) + " values but y has " +
                  std::to_string(s.y.size()));
    }
    detail::check_finite(w, "x", s.x, false);
    detail::check_finite(w, "y", s.y, true);
    detail::check_finite(w, "err", s.err, true);
    bool any = false;
    for (size_t k = 0; k < s.y.size(); ++k) {
      any = any || !std::isnan(s.y[k]);
      if (!s.err.empty()) {
        if (s.err[k] < 0) fail(w, "err[" + std::to_string(k) + "] is negative");
        if (std::isnan(s.err[k]) && !std::isnan(s.y[k])) {
          fail(w, "err[" + std::to_string(k) + "] is NaN but y[" + std::to_string(k) + "] is not");
        }
      }
      if (!plot.x_categories.empty()) {
        const double x = s.x[k];
        if (x != std::round(x) || x < 0 || x >= double(plot.x_categories.size())) {
          fail(w, "x[" + std::to_string(k) + "] = " + std::to_string(x) +
                      " is not a category index (0.." +
                      std::to_string(plot.x_categories.size() - 1) + ")");
        }
      }
    }
    if (!any) fail(w, "has no y value that is not NaN");
  }
}

}  // namespace

double series_offset(const LinePlot& plot, int i) {
  return (i - (static_cast<double>(plot.series.size()) - 1) / 2) * plot.dodge;
}

Axes line_plot(const LinePlot& plot, const std::string& path) {
  check(plot);
  double x_lo = INFINITY, x_hi = -INFINITY, y_lo = INFINITY, y_hi = -INFINITY;
  for (const Series& s : plot.series) {
    for (size_t k = 0; k < s.x.size(); ++k) {
      x_lo = std::min(x_lo, s.x[k]);
      x_hi = std::max(x_hi, s.x[k]);
      if (std::isnan(s.y[k])) continue;
      const double e = s.err.empty() ? 0 : s.err[k];
      y_lo = std::min(y_lo, s.y[k] - e);
      y_hi = std::max(y_hi, s.y[k] + e);
    }
  }
  detail::Canvas cv(plot.frame.width, plot.frame.height);
  const detail::AxisSpec xs = plot.x_categories.empty()
                                  ? detail::numeric_axis(x_lo, x_hi, {}, {}, false)
                                  : detail::category_axis(plot.x_categories);
  const detail::AxisSpec ys =
      detail::numeric_axis(y_lo, y_hi, plot.frame.y_min, plot.frame.y_max, false);
  const Axes ax = detail::draw_frame(cv, plot.frame, xs, ys, plot.x_categories.empty());

  std::vector<P> obstacles;
  std::vector<detail::LegendEntry> legend;
  for (size_t i = 0; i < plot.series.size(); ++i) {
    const Series& s = plot.series[i];
    const Color c = s.color.value_or(palette(static_cast<int>(i)));
    const detail::Marker m = detail::marker_for(static_cast<int>(i));
    const double shift = series_offset(plot, static_cast<int>(i));
    // Error bars first, so the line and markers sit on top of them.
    for (size_t k = 0; k < s.err.size(); ++k) {
      if (std::isnan(s.y[k]) || s.err[k] <= 0) continue;
      const double px = ax.px(s.x[k]) + shift;
      const P lo{px, ax.py(s.y[k] - s.err[k])}, hi{px, ax.py(s.y[k] + s.err[k])};
      cv.line(lo, hi, c, 1.5);
      cv.line({px - 4, lo.y}, {px + 4, lo.y}, c, 1.5);
      cv.line({px - 4, hi.y}, {px + 4, hi.y}, c, 1.5);
      obstacles.push_back(lo);
      obstacles.push_back(hi);
    }
    // The line breaks at missing (NaN) points.
    std::vector<P> run;
    auto flush = [&] {
      cv.polyline(run, c, s.reference ? 1.8 : 2.2, s.reference);
      for (size_t k = 0; k + 1 < run.size(); ++k)
        detail::sample_segment(run[k], run[k + 1], obstacles);
      run.clear();
    };
    for (size_t k = 0; k < s.x.size(); ++k) {
      if (std::isnan(s.y[k])) {
        flush();
        continue;
      }
      run.push_back({ax.px(s.x[k]) + shift, ax.py(s.y[k])});
    }
    flush();
    if (plot.markers) {
      for (size_t k = 0; k < s.x.size(); ++k) {
        if (std::isnan(s.y[k])) continue;
        const P p{ax.px(s.x[k]) + shift, ax.py(s.y[k])};
        cv.marker(p, m, 4.5, c, s.reference);
        obstacles.push_back(p);
      }
    }
    if (!s.name.empty()) {
      legend.push_back(
          {detail::LegendEntry::line, s.name, c, s.reference, s.reference, plot.markers, m});
    }
  }
  detail::draw_legend(cv, ax, legend, obstacles);
  cv.save_png(path);
  return ax;
}

}  // namespace tess::report
