// scatter_plot: jitter is deterministic and bounded, points sit at their jittered x, the
// mean line passes through each x's mean, bad groups are named.
#include "tess/report/scatter_plot.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "image_check.hpp"

namespace tess::report {
namespace {

ScatterPlot counts() {
  ScatterPlot p;
  p.frame = test::percent_frame();
  p.integer_x = true;
  p.jitter = 0.15;
  p.seed = 3;
  p.groups.push_back({"g", {0, 0, 1, 2, 2}, {10, 30, 50, 70, 90}, colors::purple});
  return p;
}

TEST(ScatterPlot, JitterIsDeterministicBoundedAndSeeded) {
  ScatterPlot p = counts();
  bool moved = false;
  for (int i = 0; i < 5; ++i) {
    const double x = jittered_x(p, 0, i);
    EXPECT_EQ(x, jittered_x(p, 0, i));
    EXPECT_LE(std::fabs(x - p.groups[0].x[i]), p.jitter);
    moved = moved || x != p.groups[0].x[i];
  }
  EXPECT_TRUE(moved);
  ScatterPlot q = p;
  q.seed = 4;
  EXPECT_NE(jittered_x(p, 0, 2), jittered_x(q, 0, 2));
  q.jitter = 0;
  EXPECT_EQ(jittered_x(q, 0, 2), 1.0);
}

TEST(ScatterPlot, PointsAtTheirJitteredPositions) {
  const auto dir = test::scratch_dir();
  const ScatterPlot p = counts();
  const Axes ax = scatter_plot(p, (dir / "a.png").string());
  const cv::Mat img = test::read_png(dir / "a.png");
  for (int i = 0; i < 5; ++i) {
    EXPECT_TRUE(
        test::color_near(img, ax.px(jittered_x(p, 0, i)), ax.py(p.groups[0].y[i]), colors::purple))
        << "point " << i;
  }
  // Ticks are whole numbers, so 0 and 2 are inside the range with room for the jitter.
  EXPECT_LT(ax.x_lo, -p.jitter);
  EXPECT_GT(ax.x_hi, 2 + p.jitter);
}

TEST(ScatterPlot, MeanLineThroughTheMeanAtEachX) {
  const auto dir = test::scratch_dir();
  ScatterPlot p = counts();
  p.mean_line = true;
  p.jitter = 0.3;  // points move away from x = 0 and 2
  const Axes ax = scatter_plot(p, (dir / "a.png").string());
  const cv::Mat img = test::read_png(dir / "a.png");
  // The mean line is the group colour darkened; at x=0 the mean is 20, at 2 it is 80.
  const Color mean{143, 85, 117};
  EXPECT_TRUE(test::color_near(img, ax.px(0), ax.py(20), mean, 2, 14));
  EXPECT_TRUE(test::color_near(img, ax.px(2), ax.py(80), mean, 2, 14));
  EXPECT_TRUE(test::color_near(img, ax.px(1.5), ax.py(65), mean, 2, 14));
  EXPECT_FALSE(test::color_near(img, ax.px(1.5), ax.py(30), mean, 2, 14));
}

TEST(ScatterPlot, SameInputSameBytes) {
  const auto dir = test::scratch_dir();
  scatter_plot(counts(), (dir / "a.png").string());
  scatter_plot(counts(), (dir / "b.png").string());
  EXPECT_EQ(test::read_bytes(dir / "a.png"), test::read_bytes(dir / "b.png"));
}

TEST(ScatterPlot, BadInputNamesTheGroup) {
  const auto dir = test::scratch_dir();
  auto msg = [&](const ScatterPlot& p) {
    return test::invalid_message([&] { scatter_plot(p, (dir / "a.png").string()); });
  };
  ScatterPlot p = counts();
  p.groups[0].y[3] = NAN;
  EXPECT_EQ(msg(p), "scatter_plot: group 'g': y[3] is NaN");
  p = counts();
  p.groups[0].x.push_back(1);
  EXPECT_EQ(msg(p), "scatter_plot: group 'g': x has 6 values but y has 5");
  p = counts();
  p.groups.clear();
  EXPECT_EQ(msg(p), "scatter_plot: no point groups to draw");
  p = counts();
  p.jitter = -1;
  EXPECT_EQ(msg(p), "scatter_plot: jitter must be finite and >= 0");
}

}  // namespace
}  // namespace tess::report
