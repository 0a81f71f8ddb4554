// Heatmaps: a cell per (row, column) coloured on a viridis scale with its value printed,
// grey "not evaluated" cells, outlined marked cells, a colour bar and a small legend.
#include "tess/report/grid_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "canvas.hpp"
#include "io.hpp"

namespace tess::report {
namespace {

using detail::Align;
using detail::fail;
using detail::VAlign;

constexpr double kBarWidth = 16;

void check(const GridPlot& plot) {
  const std::string where = "grid_plot";
  detail::check_size(where, plot.width, plot.height);
  if (plot.rows.empty() || plot.cols.empty()) fail(where, "needs row and column labels");
  if (!std::isfinite(plot.lo) || !std::isfinite(plot.hi) || plot.lo >= plot.hi) {
    fail(where, "colour scale [lo, hi] is empty or not finite");
  }
  if (plot.decimals < 0 || plot.decimals > 6) fail(where, "decimals must be 0..6");
  const size_t R = plot.rows.size(), C = plot.cols.size();
  if (plot.values.size() != R) {
    fail(where, "values has " + std::to_string(plot.values.size()) + " rows but there are " +
                    std::to_string(R) + " row labels");
  }
  for (size_t r = 0; r < R; ++r) {
    const std::string row = "values[" + std::to_string(r) + "]";
    if (plot.values[r].size() != C) {
      fail(where, row + " has " + std::to_string(plot.values[r].size()) + " cells but there are " +
                      std::to_string(C) + " columns");
    }
    detail::check_finite(where, row, plot.values[r], true);
    for (size_t c = 0; c < C; ++c) {
      const double v = plot.values[r][c];
      if (!std::isnan(v) && (v < plot.lo || v > plot.hi)) {
        char buf[64];
        std::snprintf(buf, sizeof buf, " = %g is outside [%g, %g]", v, plot.lo, plot.hi);
        fail(where, row + "[" + std::to_string(c) + "]" + buf);
      }
    }
  }
  if (!plot.marked.empty()) {
    if (plot.marked.size() != R) fail(where, "marked must be empty or have one row per row label");
    for (size_t r = 0; r < R; ++r) {
      if (plot.marked[r].size() != C) {
        fail(where, "marked[" + std::to_string(r) + "] has " +
                        std::to_string(plot.marked[r].size()) + " cells but there are " +
                        std::to_string(C) + " columns");
      }
    }
  }
}

double luminance(Color c) { return (0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b) / 255; }

}  // namespace

Rect GridLayout::cell(int r, int c) const {
  const int x0 = static_cast<int>(std::lround(left + c * cell_w)) + gap;
  const int x1 = static_cast<int>(std::lround(left + (c + 1) * cell_w)) - gap;
  const int y0 = static_cast<int>(std::lround(top + r * cell_h)) + gap;
  const int y1 = static_cast<int>(std::lround(top + (r + 1) * cell_h)) - gap;
  return Rect{x0, y0, x1 - x0, y1 - y0};
}

GridLayout grid_plot(const GridPlot& plot, const std::string& path) {
  check(plot);
  detail::Canvas cv(plot.width, plot.height);
  using detail::kLabelFont;
  using detail::kTickFont;
  const double th = cv.text_height(kTickFont), lh = cv.text_height(kLabelFont);
  const int R = static_cast<int>(plot.rows.size()), C = static_cast<int>(plot.cols.size());
  const bool any_marked = [&] {
    for (const auto& row : plot.marked)
      for (bool m : row)
        if (m) return true;
    return false;
  }();
  const bool any_nan = [&] {
    for (const auto& row : plot.values)
      for (double v : row)
        if (std::isnan(v)) return true;
    return false;
  }();

  // Margins from the texts around the grid.
  double row_w = 0;
  for (const std::string& s : plot.rows) row_w = std::max(row_w, cv.text_width(s, kTickFont));
  const std::vector<double> bar_ticks = nice_ticks(plot.lo, plot.hi, 5);
  const double bar_step = bar_ticks.size() > 1 ? bar_ticks[1] - bar_ticks[0] : 1;
  double tick_w = 0;
  for (double t : bar_ticks)
    tick_w = std::max(tick_w, cv.text_width(tick_label(t, bar_step), kTickFont));
  double legend_w = 0;
  if (any_marked) legend_w = std::max(legend_w, cv.text_width(plot.marked_label, kTickFont));
  if (any_nan) legend_w = std::max(legend_w, cv.text_width("not evaluated", kTickFont));
  const double bar_block = kBarWidth + 6 + tick_w + (plot.scale_label.empty() ? 0 : 10 + lh);
  const double right_w = 22 + std::max(bar_block, legend_w > 0 ? 20 + legend_w : 0.0) + 14;

  GridLayout out;
  out.left = static_cast<int>(std::ceil(12 + (plot.y_label.empty() ? 0 : lh + 14) + row_w + 8));
  out.top =
      static_cast<int>(plot.title.empty() ? 16 : 16 + cv.text_height(detail::kTitleFont) + 18);
  const double right = plot.width - right_w;
  const double bottom = plot.height - (10 + th + 10 + (plot.x_label.empty() ? 0 : lh + 14));
  if (right - out.left < 4 * C || bottom - out.top < 4 * R) {
    fail("grid_plot", "image " + std::to_string(plot.width) + "x" + std::to_string(plot.height) +
                          " is too small for " + std::to_string(R) + "x" + std::to_string(C) +
                          " cells");
  }
  out.cell_w = (right - out.left) / C;
  out.cell_h = (bottom - out.top) / R;
  out.gap = (out.cell_w < 10 || out.cell_h < 10) ? 0 : 1;

  // Cells, their values, and outlines of the marked ones.
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", plot.decimals, plot.hi);
  const double font = std::min({kTickFont + 0.04, (out.cell_h - 4) * 0.42 / th * kTickFont,
                                (out.cell_w - 6) / cv.text_width(buf, kTickFont) * kTickFont});
  for (int r = 0; r < R; ++r) {
    for (int c = 0; c < C; ++c) {
      const Rect k = out.cell(r, c);
      const double v = plot.values[r][c];
      const Color fillc = std::isnan(v) ? colors::not_evaluated : scale_color(v, plot.lo, plot.hi);
      cv.rect(k.x, k.y, k.x + k.w, k.y + k.h, fillc);
      if (!std::isnan(v) && font >= 0.25) {
        std::snprintf(buf, sizeof buf, "%.*f", plot.decimals, v);
        const Color tc = luminance(fillc) < 0.45 ? colors::white : colors::text;
        cv.text(buf, {k.x + k.w / 2.0, k.y + k.h / 2.0}, font, tc, Align::center, VAlign::middle);
      }
      if (!plot.marked.empty() && plot.marked[r][c]) {
        cv.rect_outline(k.x + 1.25, k.y + 1.25, k.x + k.w - 1.25, k.y + k.h - 1.25, colors::marked,
                        2.5);
      }
    }
  }

  // Row labels left, column labels below, then the axis labels and title.
  // Many rows: labels shrink with the rows so they do not run into each other.
  const double row_font = std::max(0.25, std::min(kTickFont, kTickFont * (out.cell_h - 3) / th));
  for (int r = 0; r < R; ++r) {
    cv.text(plot.rows[r], {out.left - 8.0, out.top + (r + 0.5) * out.cell_h}, row_font,
            colors::text, Align::right, VAlign::middle);
  }
  for (int c = 0; c < C; ++c) {
    cv.text(plot.cols[c], {out.left + (c + 0.5) * out.cell_w, bottom + 8}, kTickFont, colors::text,
            Align::center, VAlign::top);
  }
  const double mid_x = (out.left + right) / 2;
  if (!plot.title.empty()) {
    cv.text(plot.title, {plot.width / 2.0, 16},
            cv.fit(plot.title, detail::kTitleFont, plot.width - 24.0, true), colors::text,
            Align::center, VAlign::top, true);
  }
  if (!plot.x_label.empty()) {
    cv.text(plot.x_label, {mid_x, plot.height - 12.0}, kLabelFont, colors::text, Align::center);
  }
  if (!plot.y_label.empty()) {
    cv.vertical_text(plot.y_label, {12 + lh / 2, (out.top + bottom) / 2}, kLabelFont, colors::text);
  }

  // Colour bar: lo at the bottom, ticks at round values.
  const double bx = std::round(right + 22);
  const double bar_h = std::round(std::max(80.0, (bottom - out.top) * 0.62));
  out.colorbar = Rect{int(bx), out.top, int(kBarWidth), int(bar_h)};
  const int strips = static_cast<int>(bar_h);
  for (int i = 0; i < strips; ++i) {
    const double v = plot.lo + (plot.hi - plot.lo) * (i + 0.5) / strips;
    const double y1 = out.top + bar_h - i;
    cv.rect(bx, y1 - 1, bx + kBarWidth, y1, scale_color(v, plot.lo, plot.hi));
  }
  cv.rect_outline(bx - 0.5, out.top - 0.5, bx + kBarWidth + 0.5, out.top + bar_h + 0.5,
                  Color{190, 190, 190}, 1);
  for (double t : bar_ticks) {
    const double y =
        std::floor(out.top + bar_h - (t - plot.lo) / (plot.hi - plot.lo) * bar_h) + 0.5;
    cv.line({bx + kBarWidth, y}, {bx + kBarWidth + 3, y}, Color{150, 150, 150}, 1);
    cv.text(tick_label(t, bar_step), {bx + kBarWidth + 6, y}, kTickFont, colors::text, Align::left,
            VAlign::middle);
  }
  if (!plot.scale_label.empty()) {
    cv.vertical_text(plot.scale_label,
                     {bx + kBarWidth + 6 + tick_w + 10 + lh / 2, out.top + bar_h / 2}, kLabelFont,
                     colors::text);
  }

  // Legend of the two cell kinds that are not values.
  double ly = out.top + bar_h + 22;
  if (any_nan) {
    cv.rect(bx, ly, bx + 14, ly + 14, colors::not_evaluated);
    cv.text("not evaluated", {bx + 20, ly + 7}, kTickFont, colors::text, Align::left,
            VAlign::middle);
    ly += 22;
  }
  if (any_marked) {
    cv.rect_outline(bx + 1.25, ly + 1.25, bx + 12.75, ly + 12.75, colors::marked, 2.5);
    cv.text(plot.marked_label, {bx + 20, ly + 7}, kTickFont, colors::text, Align::left,
            VAlign::middle);
  }
  cv.save_png(path);
  return out;
}

}  // namespace tess::report
