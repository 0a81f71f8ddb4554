// Sankey-style flow diagrams: columns of nodes, links as smooth bands whose thickness is
// proportional to their counts (e.g. how episodes split into failure classes, stage by stage).
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "tess/report/axes.hpp"
#include "tess/report/color.hpp"

namespace tess::report {

struct FlowNode {
  std::string label = {};
  int column = 0;                   // stage, 0 = leftmost
  std::optional<Color> color = {};  // else the palette colour of the node's index
};

struct FlowLink {
  int from = 0, to = 0;  // node indices; to's column must be right of from's
  double count = 0;      // finite, >= 0
};

struct FlowPlot {
  std::string title = {};
  int width = 800, height = 500;
  std::vector<FlowNode> nodes = {};
  std::vector<FlowLink> links = {};
  std::vector<std::string> column_labels = {};  // empty or one per column, drawn above the columns
  bool percent = true;  // node labels show the share of the first column's total
};

struct FlowLayout {
  std::vector<Rect> nodes = {};  // parallel to FlowPlot::nodes
  double scale = 0;              // pixels per count
  // Per link: the band's top edge at its source and its target, and its thickness.
  struct Band {
    double x0 = 0, y0 = 0, x1 = 0, y1 = 0, thickness = 0;
  };
  std::vector<Band> bands = {};  // parallel to FlowPlot::links
  // The top edge of band l at pixel x (x0 <= x <= x1); the band covers [top, top + thickness].
  double band_top(int l, double x) const;
};

FlowLayout flow_plot(const FlowPlot& plot, const std::string& path);

}  // namespace tess::report
