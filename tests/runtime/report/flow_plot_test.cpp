// flow_plot: band thickness is proportional to counts (measured in the PNG), bands are the
// blended colour of their target, nodes stack, bad links are named.
#include "tess/report/flow_plot.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "image_check.hpp"

namespace tess::report {
namespace {

FlowPlot split() {
  FlowPlot p;
  p.nodes = {
      {"all", 0, Color{120, 120, 120}}, {"done", 1, colors::blue}, {"failed", 1, colors::orange}};
  p.links = {{0, 1, 70}, {0, 2, 30}};
  return p;
}

// Runs of inked pixels down column x, (first row, length); a pixel counts when it is
// more than half-way from white to the band colours, so anti-aliased edges split evenly.
std::vector<std::pair<int, int>> runs(const cv::Mat& img, int x) {
  std::vector<std::pair<int, int>> out;
  int start = -1;
  for (int y = 0; y <= img.rows; ++y) {
    bool ink = false;
    if (y < img.rows) {
      const Color c = test::pixel(img, x, y);
      ink = (255 - c.r) + (255 - c.g) + (255 - c.b) > 60;
    }
    if (ink && start < 0) start = y;
    if (!ink && start >= 0) {
      out.push_back({start, y - start});
      start = -1;
    }
  }
  return out;
}

TEST(FlowPlot, BandThicknessIsProportionalToCounts) {
  const auto dir = test::scratch_dir();
  const FlowLayout lay = flow_plot(split(), (dir / "a.png").string());
  ASSERT_EQ(lay.bands.size(), 2u);
  EXPECT_NEAR(lay.bands[0].thickness, 70 * lay.scale, 1e-9);
  EXPECT_NEAR(lay.bands[1].thickness, 30 * lay.scale, 1e-9);
  // The source node is as tall as the whole flow.
  EXPECT_NEAR(lay.nodes[0].h, 100 * lay.scale, 1.0);

  const cv::Mat img = test::read_png(dir / "a.png");
  const int xm = static_cast<int>((lay.bands[0].x0 + lay.bands[0].x1) / 2);
  const auto r = runs(img, xm);
  ASSERT_EQ(r.size(), 2u) << "bands should be apart at the middle";
  EXPECT_NEAR(r[0].second, lay.bands[0].thickness, 2.0);
  EXPECT_NEAR(r[1].second, lay.bands[1].thickness, 2.0);
  EXPECT_NEAR(double(r[0].second) / r[1].second, 70.0 / 30.0, 0.15);
  EXPECT_NEAR(r[0].first, lay.band_top(0, xm + 0.5), 1.5);
}

TEST(FlowPlot, BandsAreTheirTargetsColourOverWhite) {
  const auto dir = test::scratch_dir();
  const FlowLayout lay = flow_plot(split(), (dir / "a.png").string());
  const cv::Mat img = test::read_png(dir / "a.png");
  auto blend = [](Color c) {
    auto m = [](int v) { return static_cast<std::uint8_t>(std::lround(255 * 0.58 + v * 0.42)); };
    return Color{m(c.r), m(c.g), m(c.b)};
  };
  const double xm = (lay.bands[0].x0 + lay.bands[0].x1) / 2;
  for (int l = 0; l < 2; ++l) {
    const double y = lay.band_top(l, xm) + lay.bands[l].thickness / 2;
    const Color want = blend(l == 0 ? colors::blue : colors::orange);
    EXPECT_TRUE(test::near(test::pixel(img, xm, y), want, 3))
        << "band " << l << " got " << test::str(test::pixel(img, xm, y)) << " want "
        << test::str(want);
  }
  // Nodes are solid.
  const Rect& n = lay.nodes[1];
  EXPECT_TRUE(test::near(test::pixel(img, n.x + n.w / 2.0, n.y + n.h / 2.0), colors::blue, 2));
}

TEST(FlowPlot, SameInputSameBytes) {
  const auto dir = test::scratch_dir();
  flow_plot(split(), (dir / "a.png").string());
  flow_plot(split(), (dir / "b.png").string());
  EXPECT_EQ(test::read_bytes(dir / "a.png"), test::read_bytes(dir / "b.png"));
}

TEST(FlowPlot, BadLinksAreNamed) {
  const auto dir = test::scratch_dir();
  auto msg = [&](const FlowPlot& p) {
    return test::invalid_message([&] { flow_plot(p, (dir / "a.png").string()); });
  };
  FlowPlot p = split();
  p.links[1].to = 5;
  EXPECT_EQ(msg(p), "flow_plot: link 1: to = 5 is not a node index (0..2)");
  p = split();
  p.links.push_back({1, 2, 3});
  EXPECT_EQ(
      msg(p),
      "flow_plot: link 2: goes from 'done' (column 1) to 'failed' (column 1); links must go right");
  p = split();
  p.links[0].count = NAN;
  EXPECT_EQ(msg(p), "flow_plot: link 0: count is NaN");
  p = split();
  p.links[0].count = 0;
  p.links[1].count = 0;
  EXPECT_EQ(msg(p), "flow_plot: nothing flows: no link has a positive count");
  p = split();
  p.column_labels = {"one"};
  EXPECT_EQ(msg(p), "flow_plot: column_labels has 1 labels but there are 2 columns");
}

}  // namespace
}  // namespace tess::report
