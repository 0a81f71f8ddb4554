// Sankey-style flows: nodes stacked in columns with heights proportional to their counts, and
// links drawn as bands between cubic Bezier edges, thickness proportional to their counts.
#include "tess/report/flow_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

#include "canvas.hpp"
#include "io.hpp"

namespace tess::report {
namespace {

using detail::Align;
using detail::fail;
using detail::P;
using detail::VAlign;

constexpr double kNodeWidth = 14, kGap = 24, kBandAlpha = 0.42;

void check(const FlowPlot& plot) {
  const std::string where = "flow_plot";
  detail::check_size(where, plot.width, plot.height);
  if (plot.nodes.empty()) fail(where, "no nodes");
  const int n = static_cast<int>(plot.nodes.size());
  int columns = 0;
  for (int i = 0; i < n; ++i) {
    if (plot.nodes[i].column < 0) {
      fail(where,
           "node " + std::to_string(i) + " ('" + plot.nodes[i].label + "') has a negative column");
    }
    columns = std::max(columns, plot.nodes[i].column + 1);
  }
  if (!plot.column_labels.empty() && int(plot.column_labels.size()) != columns) {
    fail(where, "column_labels has " + std::to_string(plot.column_labels.size()) +
                    " labels but there are " + std::to_string(columns) + " columns");
  }
  double total = 0;
  for (size_t l = 0; l < plot.links.size(); ++l) {
    const FlowLink& k = plot.links[l];
    const std::string w = where + ": link " + std::to_string(l);
    for (int end : {k.from, k.to}) {
      if (end < 0 || end >= n) {
        fail(w, (end == k.from ? "from = " : "to = ") + std::to_string(end) +
                    " is not a node index (0.." + std::to_string(n - 1) + ")");
      }
    }
    const FlowNode &a = plot.nodes[k.from], &b = plot.nodes[k.to];
    if (b.column <= a.column) {
      fail(w, "goes from '" + a.label + "' (column " + std::to_string(a.column) + ") to '" +
                  b.label + "' (column " + std::to_string(b.column) + "); links must go right");
    }
    if (std::isnan(k.count)) fail(w, "count is NaN");
    if (!std::isfinite(k.count) || k.count < 0) {
      fail(w, "count " + std::to_string(k.count) + " must be finite and >= 0");
    }
    total += k.count;
  }
  if (!(total > 0)) fail(where, "nothing flows: no link has a positive count");
}

std::string count_text(double v) {
  char buf[48];
  if (v == std::round(v))
    std::snprintf(buf, sizeof buf, "%.0f", v);
  else
    std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}

// Horizontal position of the band edge at parameter t (control points at the middle x).
double bezier_x(const FlowLayout::Band& b, double t) {
  const double xm = (b.x0 + b.x1) / 2, u = 1 - t;
  return u * u * u * b.x0 + 3 * u * u * t * xm + 3 * u * t * t * xm + t * t * t * b.x1;
}
double bezier_y(const FlowLayout::Band& b, double t) {
  return b.y0 + (b.y1 - b.y0) * t * t * (3 - 2 * t);
}

}  // namespace

double FlowLayout::band_top(int l, double x) const {
  const Band& b = bands.at(l);
  double lo = 0, hi = 1;
  for (int i = 0; i < 60; ++i) {
    const double mid = (lo + hi) / 2;
    (bezier_x(b, mid) < x ? lo : hi) = mid;
  }
  return bezier_y(b, (lo + hi) / 2);
}

namespace {

// Where one node's label goes and how large its two lines are.
struct LabelPlace {
  double x = 0, y = 0, width = 0;  // top left corner
  double name_font = 0, count_font = 0;
  bool veil = false;  // a middle column's label, over the bands
};

// Everything a flow plot's drawing needs, computed before anything is drawn.
struct FlowGeometry {
  int n = 0, columns = 0;
  std::vector<double> value;                        // per node: the larger of what flows in and out
  std::vector<std::string> name, count;             // per node: its label's two lines
  double lh = 0, th = 0;                            // label and tick text heights
  double block = 0;                                 // height of a two-line label
  double left = 0, right = 0, top = 0, bottom = 0;  // the nodes' area
  std::vector<std::vector<int>> col;                // node indices per column
  std::vector<double> node_x, node_y, node_h;
  std::vector<LabelPlace> labels;  // per node
  FlowLayout lay;
};

// A node's value is the larger of what flows in and what flows out.
void node_values(const FlowPlot& plot, FlowGeometry& g) {
  const int n = g.n = static_cast<int>(plot.nodes.size());
  for (const FlowNode& f : plot.nodes) g.columns = std::max(g.columns, f.column + 1);
  std::vector<double> in(n, 0), out(n, 0);
  g.value.assign(n, 0);
  for (const FlowLink& k : plot.links) {
    out[k.from] += k.count;
    in[k.to] += k.count;
  }
  for (int i = 0; i < n; ++i) g.value[i] = std::max(in[i], out[i]);
}

// Label texts: the name, then the count and its share of the first column.
void label_texts(const FlowPlot& plot, FlowGeometry& g) {
  const int n = g.n;
  double first_total = 0;
  for (int i = 0; i < n; ++i) {
    if (plot.nodes[i].column == 0) first_total += g.value[i];
  }
  g.name.resize(n);
  g.count.resize(n);
  for (int i = 0; i < n; ++i) {
    g.name[i] = plot.nodes[i].label;
    g.count[i] = count_text(g.value[i]);
    if (plot.percent && first_total > 0) {
      char buf[32];
      std::snprintf(buf, sizeof buf, " (%.1f%%)", 100 * g.value[i] / first_total);
      g.count[i] += buf;
    }
  }
}

// The nodes' area: inside the margins, the outer columns' labels, the title and column labels.
void plot_area(const FlowPlot& plot, const detail::Canvas& cv, FlowGeometry& g) {
  using detail::kLabelFont;
  using detail::kTickFont;
  const int n = g.n, columns = g.columns;
  g.lh = cv.text_height(kLabelFont);
  g.th = cv.text_height(kTickFont);
  auto label_w = [&](int i) {
    return std::max(cv.text_width(g.name[i], kLabelFont, true),
                    cv.text_width(g.count[i], kTickFont));
  };
  double left_w = 0, right_w = 0;
  for (int i = 0; i < n; ++i) {
    if (plot.nodes[i].column == 0) left_w = std::max(left_w, label_w(i));
    if (plot.nodes[i].column == columns - 1 && columns > 1) right_w = std::max(right_w, label_w(i));
  }
  g.left = 16 + left_w + 10;
  g.right = plot.width - (16 + right_w + 10);
  g.top = plot.title.empty() ? 16 : 16 + cv.text_height(detail::kTitleFont) + 18;
  if (!plot.column_labels.empty()) g.top += g.th + 14;
  g.bottom = plot.height - 16.0;
  if (g.right - g.left < kNodeWidth * columns + 40 || g.bottom - g.top < 60) {
    fail("flow_plot", "image " + std::to_string(plot.width) + "x" + std::to_string(plot.height) +
                          " is too small for its labels");
  }
}

// Scale: the fullest column fills the height, gaps and zero-count nodes included. Each column's
// nodes are stacked, centred vertically, the columns spread evenly from left to right.
void place_nodes(const FlowPlot& plot, FlowGeometry& g) {
  const int n = g.n, columns = g.columns;
  const double left = g.left, right = g.right, top = g.top, bottom = g.bottom;
  const std::vector<double>& value = g.value;
  FlowLayout& lay = g.lay;
  lay.scale = INFINITY;
  g.col.assign(columns, {});
  for (int i = 0; i < n; ++i) g.col[plot.nodes[i].column].push_back(i);
  constexpr double kZero = 2;  // height of a node nothing flows through
  for (const auto& c : g.col) {
    double total = 0, fixed = kGap * (std::max<size_t>(c.size(), 1) - 1);
    for (int i : c) {
      total += value[i];
      if (value[i] == 0) fixed += kZero;
    }
    if (total > 0) lay.scale = std::min(lay.scale, (bottom - top - fixed) / total);
  }
  g.node_x.assign(n, 0);
  g.node_y.assign(n, 0);
  g.node_h.assign(n, 0);
  for (int c = 0; c < columns; ++c) {
    double h = kGap * (std::max<size_t>(g.col[c].size(), 1) - 1);
    for (int i : g.col[c]) h += std::max(value[i] * lay.scale, value[i] == 0 ? kZero : 0.0);
    double y = top + (bottom - top - h) / 2;
    const double x = columns == 1 ? left : left + c * (right - left - kNodeWidth) / (columns - 1);
    for (int i : g.col[c]) {
      g.node_x[i] = std::round(x);
      g.node_y[i] = y;
      g.node_h[i] = value[i] == 0 ? kZero : value[i] * lay.scale;
      y += g.node_h[i] + kGap;
    }
  }
  lay.nodes.resize(n);
  for (int i = 0; i < n; ++i) {
    lay.nodes[i] =
        Rect{int(g.node_x[i]), int(std::lround(g.node_y[i])), int(kNodeWidth),
             std::max(1, int(std::lround(g.node_y[i] + g.node_h[i]) - std::lround(g.node_y[i])))};
  }
}

// Bands leave a node in the order of their targets' heights and enter in their sources'.
void stack_bands(const FlowPlot& plot, FlowGeometry& g) {
  const int n = g.n;
  const std::vector<double>& node_y = g.node_y;
  FlowLayout& lay = g.lay;
  const size_t L = plot.links.size();
  lay.bands.resize(L);
  std::vector<int> order(L);
  std::iota(order.begin(), order.end(), 0);
  auto stack = [&](bool at_source) {
    std::vector<int> o = order;
    std::stable_sort(o.begin(), o.end(), [&](int a, int b) {
      const int ea = at_source ? plot.links[a].to : plot.links[a].from;
      const int eb = at_source ? plot.links[b].to : plot.links[b].from;
      return node_y[ea] < node_y[eb];
    });
    std::vector<double> offset(n, 0);
    for (int l : o) {
      const FlowLink& k = plot.links[l];
      const int node = at_source ? k.from : k.to;
      FlowLayout::Band& b = lay.bands[l];
      b.thickness = k.count * lay.scale;
      (at_source ? b.y0 : b.y1) = node_y[node] + offset[node];
      offset[node] += b.thickness;
    }
  };
  stack(true);
  stack(false);
  for (size_t l = 0; l < L; ++l) {
    FlowLayout::Band& b = lay.bands[l];
    b.x0 = g.node_x[plot.links[l].from] + kNodeWidth;
    b.x1 = g.node_x[plot.links[l].to];
  }
}

// Labels: left of the first column, right of the others; pushed apart where they would meet.
void place_labels(const FlowPlot& plot, const detail::Canvas& cv, FlowGeometry& g) {
  using detail::kLabelFont;
  using detail::kTickFont;
  const int columns = g.columns;
  const double block = g.block = g.lh + 6 + g.th;
  g.labels.resize(g.n);
  for (int c = 0; c < columns; ++c) {
    std::vector<double> y0;
    for (int i : g.col[c]) y0.push_back(g.node_y[i] + g.node_h[i] / 2 - block / 2);
    for (size_t k = 1; k < y0.size(); ++k) y0[k] = std::max(y0[k], y0[k - 1] + block + 6);
    if (!y0.empty() && y0.back() + block > g.bottom) {
      const double shift = y0.back() + block - g.bottom;
      for (double& v : y0) v -= shift;
    }
    for (size_t k = 0; k < g.col[c].size(); ++k) {
      const int i = g.col[c][k];
      const bool leftside = c == 0 && columns > 1;
      const double x = leftside ? g.node_x[i] - 8 : g.node_x[i] + kNodeWidth + 8;
      double name_font = kLabelFont, count_font = kTickFont;
      const bool middle = c > 0 && c < columns - 1;
      if (middle) {
        // Over the bands: shrunk to end before the next column, on a veil that keeps it legible.
        double room = plot.width - x;
        for (int j : g.col[c + 1]) room = std::min(room, g.node_x[j] - x - 10);
        name_font = cv.fit(g.name[i], name_font, room, true);
        count_font = cv.fit(g.count[i], count_font, room);
      }
      const double w = std::max(cv.text_width(g.name[i], name_font, true),
                                cv.text_width(g.count[i], count_font));
      const double tx = leftside ? x - w : x;
      g.labels[i] = LabelPlace{tx, y0[k], w, name_font, count_font, middle};
    }
  }
}

FlowGeometry lay_out(const FlowPlot& plot, const detail::Canvas& cv) {
  FlowGeometry g;
  node_values(plot, g);
  label_texts(plot, g);
  plot_area(plot, cv, g);
  place_nodes(plot, g);
  stack_bands(plot, g);
  place_labels(plot, cv, g);
  return g;
}

Color node_color(const FlowPlot& plot, int i) { return plot.nodes[i].color.value_or(palette(i)); }

// Each band in the colour of its target, between its top edge and the edge thickness below.
void draw_bands(detail::Canvas& cv, const FlowPlot& plot, const FlowGeometry& g) {
  for (size_t l = 0; l < g.lay.bands.size(); ++l) {
    const FlowLayout::Band& b = g.lay.bands[l];
    if (b.thickness <= 0) continue;
    constexpr int kSteps = 48;
    std::vector<P> poly;
    for (int s = 0; s <= kSteps; ++s) {
      const double t = double(s) / kSteps;
      poly.push_back({bezier_x(b, t), bezier_y(b, t)});
    }
    for (int s = kSteps; s >= 0; --s) {
      const double t = double(s) / kSteps;
      poly.push_back({bezier_x(b, t), bezier_y(b, t) + b.thickness});
    }
    cv.fill(poly, node_color(plot, plot.links[l].to), kBandAlpha);
  }
}

void draw_nodes(detail::Canvas& cv, const FlowPlot& plot, const FlowGeometry& g) {
  for (int i = 0; i < g.n; ++i) {
    cv.rect(g.node_x[i], g.node_y[i], g.node_x[i] + kNodeWidth, g.node_y[i] + g.node_h[i],
            node_color(plot, i));
  }
}

void draw_labels(detail::Canvas& cv, const FlowGeometry& g) {
  for (int c = 0; c < g.columns; ++c) {
    for (int i : g.col[c]) {
      const LabelPlace& p = g.labels[i];
      if (p.veil)
        cv.rect(p.x - 3, p.y - 3, p.x + p.width + 3, p.y + g.block + 4, colors::white, 0.7);
      cv.text(g.name[i], {p.x, p.y}, p.name_font, colors::text, Align::left, VAlign::top, true);
      cv.text(g.count[i], {p.x, p.y + g.lh + 6}, p.count_font, Color{90, 90, 90}, Align::left,
              VAlign::top);
    }
  }
}

void draw_column_labels(detail::Canvas& cv, const FlowPlot& plot, const FlowGeometry& g) {
  if (plot.column_labels.empty()) return;
  const double y = g.top - g.th - 12;
  for (int c = 0; c < g.columns; ++c) {
    if (g.col[c].empty()) continue;
    cv.text(plot.column_labels[c], {g.node_x[g.col[c][0]] + kNodeWidth / 2, y}, detail::kTickFont,
            Color{110, 110, 110}, Align::center, VAlign::top);
  }
}

void draw_title(detail::Canvas& cv, const FlowPlot& plot) {
  if (plot.title.empty()) return;
  cv.text(plot.title, {plot.width / 2.0, 16},
          cv.fit(plot.title, detail::kTitleFont, plot.width - 24.0, true), colors::text,
          Align::center, VAlign::top, true);
}

}  // namespace

FlowLayout flow_plot(const FlowPlot& plot, const std::string& path) {
  check(plot);
  detail::Canvas cv(plot.width, plot.height);
  FlowGeometry g = lay_out(plot, cv);
  draw_bands(cv, plot, g);
  draw_nodes(cv, plot, g);
  draw_labels(cv, g);
  draw_column_labels(cv, plot, g);
  draw_title(cv, plot);
  cv.save_png(path);
  return g.lay;
}

}  // namespace tess::report
