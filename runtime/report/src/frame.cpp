// Frame of an x-y plot: margins sized from the tick labels, light grid, grey spines, labels, a
// title, and a legend placed where it hides the least data.
#include "frame.hpp"

#include <algorithm>
#include <cmath>

namespace tess::report::detail {
namespace {

constexpr Color kSpine{150, 150, 150};
constexpr double kTick = 4;  // tick mark length

}  // namespace

AxisSpec numeric_axis(double lo, double hi, std::optional<double> fixed_lo,
                      std::optional<double> fixed_hi, bool integer, bool pad_lo, bool pad_hi) {
  if (fixed_lo) lo = *fixed_lo;
  if (fixed_hi) hi = *fixed_hi;
  AxisSpec a;
  std::vector<double> t = nice_ticks(lo, hi, 6, integer);
  const double step = t.size() > 1 ? t[1] - t[0] : 1;
  // Fixed ends are kept as given: ticks outside them are dropped.
  if (fixed_lo || fixed_hi) {
    std::vector<double> kept;
    const double eps = step * 1e-6;
    for (double v : t) {
      if ((!fixed_lo || v >= lo - eps) && (!fixed_hi || v <= hi + eps)) kept.push_back(v);
    }
    t = kept;
  }
  a.lo = fixed_lo ? lo : std::min(lo, t.front());
  a.hi = fixed_hi ? hi : std::max(hi, t.back());
  const double span = a.hi - a.lo;
  if (pad_lo) a.lo -= 0.04 * span;
  if (pad_hi) a.hi += 0.04 * span;
  a.ticks = t;
  for (double v : t) a.labels.push_back(tick_label(v, step));
  return a;
}

AxisSpec category_axis(const std::vector<std::string>& categories) {
  AxisSpec a;
  a.lo = -0.5;
  a.hi = static_cast<double>(categories.size()) - 0.5;
  for (size_t i = 0; i < categories.size(); ++i) a.ticks.push_back(static_cast<double>(i));
  a.labels = categories;
  return a;
}

Axes draw_frame(Canvas& cv, const Frame& f, const AxisSpec& x, const AxisSpec& y,
                bool vertical_grid) {
  const double th = cv.text_height(kTickFont), lh = cv.text_height(kLabelFont);
  double ylab_w = 0;
  for (const std::string& s : y.labels) ylab_w = std::max(ylab_w, cv.text_width(s, kTickFont));

  Axes ax;
  ax.x_lo = x.lo;
  ax.x_hi = x.hi;
  ax.y_lo = y.lo;
  ax.y_hi = y.hi;
  ax.left =
      static_cast<int>(std::ceil(12 + (f.y_label.empty() ? 0 : lh + 14) + ylab_w + kTick + 6));
  ax.right = cv.width() - 24;
  // Labels that would touch their neighbours go on two staggered rows.
  bool stagger = false;
  const double px_per = (ax.right - ax.left) / (x.hi - x.lo);
  for (size_t i = 0; i + 1 < x.ticks.size(); ++i) {
    const double room = (x.ticks[i + 1] - x.ticks[i]) * px_per;
    const double need =
        (cv.text_width(x.labels[i], kTickFont) + cv.text_width(x.labels[i + 1], kTickFont)) / 2 + 8;
    if (need > room) stagger = true;
  }
  // Staggered labels that still meet their neighbour two ticks on are made smaller.
  double xfont = kTickFont;
  for (size_t i = 0; stagger && i + 2 < x.ticks.size(); ++i) {
    const double room = (x.ticks[i + 2] - x.ticks[i]) * px_per;
    while (xfont > 0.3 &&
           (cv.text_width(x.labels[i], xfont) + cv.text_width(x.labels[i + 2], xfont)) / 2 + 8 >
               room) {
      xfont -= 0.02;
    }
  }
  const double xrow = th + 8;
  ax.top = static_cast<int>(f.title.empty() ? 16 : 16 + cv.text_height(kTitleFont) + 18);
  ax.bottom = cv.height() - static_cast<int>(std::ceil(10 + kTick + 6 + xrow * (stagger ? 2 : 1) +
                                                       (f.x_label.empty() ? 0 : lh + 12)));

  // Grid lines sit on pixel centres so they stay crisp.
  auto crisp = [](double v) { return std::floor(v) + 0.5; };
  for (size_t i = 0; i < y.ticks.size(); ++i) {
    const double py = crisp(ax.py(y.ticks[i]));
    cv.line({double(ax.left), py}, {double(ax.right), py}, colors::grid, 1);
    cv.line({ax.left - kTick, py}, {double(ax.left), py}, kSpine, 1);
    cv.text(y.labels[i], {ax.left - kTick - 5, py}, kTickFont, colors::text, Align::right,
            VAlign::middle);
  }
  for (size_t i = 0; i < x.ticks.size(); ++i) {
    const double px = crisp(ax.px(x.ticks[i]));
    if (vertical_grid) cv.line({px, double(ax.top)}, {px, double(ax.bottom)}, colors::grid, 1);
    cv.line({px, double(ax.bottom)}, {px, ax.bottom + kTick}, kSpine, 1);
    const double row = (stagger && i % 2 == 1) ? 1 : 0;
    // Centred on the tick, but kept inside the image.
    const double half = cv.text_width(x.labels[i], xfont) / 2;
    const double cx = std::clamp(px, 3 + half, cv.width() - 3 - half);
    cv.text(x.labels[i], {cx, ax.bottom + kTick + 6 + row * xrow}, xfont, colors::text,
            Align::center, VAlign::top);
  }
  cv.line({ax.left + 0.5, double(ax.top)}, {ax.left + 0.5, ax.bottom + 0.5}, kSpine, 1);
  cv.line({ax.left + 0.5, ax.bottom + 0.5}, {double(ax.right), ax.bottom + 0.5}, kSpine, 1);

  const double mid_x = (ax.left + ax.right) / 2.0;
  if (!f.title.empty()) {
    cv.text(f.title, {cv.width() / 2.0, 16}, cv.fit(f.title, kTitleFont, cv.width() - 24.0, true),
            colors::text, Align::center, VAlign::top, true);
  }
  if (!f.x_label.empty()) {
    cv.text(f.x_label, {mid_x, cv.height() - 12.0}, kLabelFont, colors::text, Align::center,
            VAlign::baseline);
  }
  if (!f.y_label.empty()) {
    cv.vertical_text(f.y_label, {12 + lh / 2, (ax.top + ax.bottom) / 2.0}, kLabelFont,
                     colors::text);
  }
  return ax;
}

void draw_legend(Canvas& cv, const Axes& ax, const std::vector<LegendEntry>& entries,
                 const std::vector<P>& obstacles) {
  if (entries.empty()) return;
  const double font = kTickFont + 0.02, row = 19, sample = 30, pad = 9;
  double text_w = 0;
  for (const LegendEntry& e : entries) text_w = std::max(text_w, cv.text_width(e.label, font));
  const double w = pad + sample + 8 + text_w + pad;
  const double h = pad + row * entries.size() + pad - 4;
  const double inset = 10;
  const double xr = ax.right - inset - w, xl = ax.left + inset, xc = (ax.left + ax.right - w) / 2;
  const double yt = ax.top + inset, yb = ax.bottom - inset - h, ym = (ax.top + ax.bottom - h) / 2;
  // Candidates in order of preference: the corners, then the middles of the edges.
  const P candidates[] = {{xr, yt}, {xl, yt}, {xr, yb}, {xl, yb},
                          {xr, ym}, {xl, ym}, {xc, yt}, {xc, yb}};
  double best_x = xr, best_y = yt;
  size_t best = obstacles.size() + 1;
  for (const P& c : candidates) {
    size_t hits = 0;
    for (const P& p : obstacles) {
      if (p.x >= c.x - 4 && p.x <= c.x + w + 4 && p.y >= c.y - 4 && p.y <= c.y + h + 4) ++hits;
    }
    if (hits < best) {
      best = hits;
      best_x = c.x;
      best_y = c.y;
    }
  }
  const double x0 = std::floor(best_x) + 0.5, y0 = std::floor(best_y) + 0.5;
  cv.rect(x0, y0, x0 + w, y0 + h, colors::white, 0.88);
  cv.rect_outline(x0, y0, x0 + w, y0 + h, Color{205, 205, 205}, 1);
  for (size_t i = 0; i < entries.size(); ++i) {
    const LegendEntry& e = entries[i];
    const double cy = y0 + pad + row * i + row / 2 - 2;
    const double sx = x0 + pad;
    switch (e.kind) {
      case LegendEntry::line:
        cv.polyline({{sx, cy}, {sx + sample, cy}}, e.color, 2, e.dashed);
        if (e.with_marker) cv.marker({sx + sample / 2, cy}, e.marker, 4, e.color, e.hollow);
        break;
      case LegendEntry::point:
        cv.marker({sx + sample / 2, cy}, e.marker, 4.2, e.color, e.hollow);
        break;
      case LegendEntry::bar:
        cv.rect(sx + 4, cy - 6, sx + sample - 4, cy + 6, e.color);
        break;
      case LegendEntry::mark:
        cv.line({sx + 4, cy}, {sx + sample - 4, cy}, e.color, 2.5);
        break;
    }
    cv.text(e.label, {sx + sample + 8, cy}, font, colors::text, Align::left, VAlign::middle);
  }
}

void sample_segment(P a, P b, std::vector<P>& out) {
  const double len = std::hypot(b.x - a.x, b.y - a.y);
  const int n = std::max(1, static_cast<int>(len / 6));
  for (int i = 0; i <= n; ++i) {
    out.push_back({a.x + (b.x - a.x) * i / n, a.y + (b.y - a.y) * i / n});
  }
}

Color darker(Color c, double f) {
  auto d = [f](std::uint8_t v) { return static_cast<std::uint8_t>(std::lround(v * f)); };
  return Color{d(c.r), d(c.g), d(c.b)};
}

Marker marker_for(int series) {
  static constexpr Marker order[] = {Marker::circle, Marker::square, Marker::triangle,
                                     Marker::diamond, Marker::down_triangle};
  return order[series % 5];
}

}  // namespace tess::report::detail
