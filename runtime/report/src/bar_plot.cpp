// Grouped bar plots with error bars, reference markers and optional value labels.
#include "tess/report/bar_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "frame.hpp"
#include "io.hpp"

namespace tess::report {
namespace {

using detail::fail;
using detail::P;

constexpr double kGroup = 0.8;  // share of a category's width its bars take
constexpr Color kErr{51, 51, 51};

void check(const BarPlot& plot) {
  const std::string where = "bar_plot";
  detail::check_frame(where, plot.frame);
  if (plot.categories.empty()) fail(where, "no categories");
  if (plot.series.empty()) fail(where, "no series to draw");
  const size_t n = plot.categories.size();
  for (size_t i = 0; i < plot.series.size(); ++i) {
    const BarSeries& s = plot.series[i];
    const std::string w =
        where + ": " + (s.name.empty() ? "series " + std::to_string(i) : "series '" + s.name + "'");
    auto sized = [&](const std::vector<double>& v, const char* what, bool optional) {
      if (optional && v.empty()) return;
      if (v.size() != n) {
        fail(w, std::string(what) + " has " + std::to_string(v.size()) + " values but there are " +
                    std::to_string(n) + " categories");
      }
    };
    sized(s.values, "values", false);
    sized(s.err, "err", true);
    sized(s.reference, "reference", true);
    detail::check_finite(w, "values", s.values, true);
    detail::check_finite(w, "err", s.err, true);
    detail::check_finite(w, "reference", s.reference, true);
    for (size_t k = 0; k < s.err.size(); ++k) {
      if (s.err[k] < 0) fail(w, "err[" + std::to_string(k) + "] is negative");
      if (std::isnan(s.err[k]) && !std::isnan(s.values[k])) {
        fail(w,
             "err[" + std::to_string(k) + "] is NaN but values[" + std::to_string(k) + "] is not");
      }
    }
  }
}

}  // namespace

double BarLayout::bar_center(int category, int series) const {
  const double w = kGroup / n_series;
  return axes.px(category - kGroup / 2 + (series + 0.5) * w);
}

BarLayout bar_plot(const BarPlot& plot, const std::string& path) {
  check(plot);
  double lo = 0, hi = 0;
  for (const BarSeries& s : plot.series) {
    for (size_t k = 0; k < s.values.size(); ++k) {
      if (!std::isnan(s.values[k])) {
        const double e = s.err.empty() ? 0 : s.err[k];
        lo = std::min(lo, s.values[k] - e);
        hi = std::max(hi, s.values[k] + e);
      }
      if (!s.reference.empty() && !std::isnan(s.reference[k])) {
        lo = std::min(lo, s.reference[k]);
        hi = std::max(hi, s.reference[k]);
      }
    }
  }
  if (hi == lo) hi = lo + 1;
  detail::Canvas cv(plot.frame.width, plot.frame.height);
  const detail::AxisSpec xs = detail::category_axis(plot.categories);
  const double y_floor = plot.frame.y_min.value_or(lo);
  const detail::AxisSpec ys =
      detail::numeric_axis(lo, hi, plot.frame.y_min, plot.frame.y_max, false, y_floor < 0, true);
  BarLayout out;
  out.axes = detail::draw_frame(cv, plot.frame, xs, ys, false);
  out.n_series = static_cast<int>(plot.series.size());
  const Axes& ax = out.axes;
  out.bar_width = (ax.px(kGroup / out.n_series) - ax.px(0));
  const double half = std::max(1.0, out.bar_width / 2 - 1);  // a 2 px gap between bars
  const double base = ax.py(std::clamp(0.0, ax.y_lo, ax.y_hi));

  std::vector<P> obstacles;
  std::vector<detail::LegendEntry> legend;
  bool any_reference = false;
  for (size_t i = 0; i < plot.series.size(); ++i) {
    const BarSeries& s = plot.series[i];
    const Color c = s.color.value_or(palette(static_cast<int>(i)));
    for (size_t k = 0; k < s.values.size(); ++k) {
      const double cx = out.bar_center(int(k), int(i));
      if (!std::isnan(s.values[k])) {
        const double top = ax.py(s.values[k]);
        cv.rect(cx - half, std::min(top, base), cx + half, std::max(top, base), c);
        for (double y = std::min(top, base); y <= std::max(top, base); y += 6) {
          for (double x = cx - half; x <= cx + half; x += 6) obstacles.push_back({x, y});
        }
        double label_y = top;
        if (!s.err.empty() && s.err[k] > 0) {
          const double e0 = ax.py(s.values[k] - s.err[k]), e1 = ax.py(s.values[k] + s.err[k]);
          const double cap = std::min(5.0, half * 0.6);
          cv.line({cx, e0}, {cx, e1}, kErr, 1.4);
          cv.line({cx - cap, e0}, {cx + cap, e0}, kErr, 1.4);
          cv.line({cx - cap, e1}, {cx + cap, e1}, kErr, 1.4);
          obstacles.push_back({cx, e1});
          label_y = std::min(label_y, e1);
        }
        if (plot.show_values) {
          char buf[32];
          std::snprintf(buf, sizeof buf, "%.1f", s.values[k]);
          cv.text(buf, {cx, label_y - 5}, detail::kTickFont * 0.92, colors::text,
                  detail::Align::center, detail::VAlign::baseline);
          obstacles.push_back({cx, label_y - 12});
        }
      }
      if (!s.reference.empty() && !std::isnan(s.reference[k])) {
        const double ry = ax.py(s.reference[k]);
        cv.line({cx - half - 2, ry}, {cx + half + 2, ry}, colors::black, 2.6);
        obstacles.push_back({cx, ry});
        any_reference = true;
      }
    }
    if (!s.name.empty()) legend.push_back({detail::LegendEntry::bar, s.name, c});
  }
  if (any_reference && !plot.reference_label.empty()) {
    legend.push_back({detail::LegendEntry::mark, plot.reference_label, colors::black});
  }
  detail::draw_legend(cv, ax, legend, obstacles);
  cv.save_png(path);
  return out;
}

}  // namespace tess::report
