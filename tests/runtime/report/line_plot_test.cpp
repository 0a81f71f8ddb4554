// line_plot: points land where the returned axes say, error bars span +-err, NaN breaks the
// line, bytes are deterministic, and bad series are named in the error.
#include "tess/report/line_plot.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "image_check.hpp"

namespace tess::report {
namespace {

using test::color_near;

LinePlot two_series() {
  LinePlot p;
  p.frame = test::percent_frame();
  p.frame.title = "t";
  p.series.push_back({"high", {0, 1, 2}, {100, 100, 100}, {}, false, colors::blue});
  p.series.push_back({"low", {0, 1, 2}, {0, 0, 0}, {}, false, colors::vermillion});
  return p;
}

TEST(LinePlot, ImageHasRequestedSize) {
  const auto dir = test::scratch_dir();
  LinePlot p = two_series();
  p.frame.width = 640;
  p.frame.height = 360;
  line_plot(p, (dir / "a.png").string());
  const cv::Mat img = test::read_png(dir / "a.png");
  EXPECT_EQ(img.cols, 640);
  EXPECT_EQ(img.rows, 360);
}

TEST(LinePlot, SeriesColourAtItsPointsAndNotAtTheOthers) {
  const auto dir = test::scratch_dir();
  const Axes ax = line_plot(two_series(), (dir / "a.png").string());
  const cv::Mat img = test::read_png(dir / "a.png");
  for (double x : {0.0, 1.0, 2.0}) {
    const double px = ax.px(x);
    EXPECT_TRUE(color_near(img, px, ax.py(100), colors::blue)) << "x=" << x;
    EXPECT_TRUE(color_near(img, px, ax.py(0), colors::vermillion)) << "x=" << x;
    EXPECT_FALSE(color_near(img, px, ax.py(0), colors::blue, 2)) << "x=" << x;
    EXPECT_FALSE(color_near(img, px, ax.py(100), colors::vermillion, 2)) << "x=" << x;
  }
  // y grows upward: 100 is drawn above 0.
  EXPECT_LT(ax.py(100), ax.py(0));
  EXPECT_GE(ax.py(100), ax.top);
  EXPECT_LE(ax.py(0), ax.bottom);
}

// One series on a 0..100 frame, without markers (only the line and error bars are drawn).
LinePlot lone(Series s) {
  LinePlot p;
  p.frame = test::percent_frame();
  p.markers = false;
  p.series.push_back(std::move(s));
  return p;
}

TEST(LinePlot, ErrorBarsExtendAboveAndBelow) {
  const auto dir = test::scratch_dir();
  const Axes ax = line_plot(lone({"s", {0, 1}, {50, 50}, {20, 0}, false, colors::green}),
                            (dir / "a.png").string());
  const cv::Mat img = test::read_png(dir / "a.png");
  const double x0 = ax.px(0);
  for (double y : {62.0, 68.0, 32.0, 38.0}) {
    EXPECT_TRUE(color_near(img, x0, ax.py(y), colors::green)) << "y=" << y;
  }
  // Nothing beyond the bar's ends, and no bar where err is 0.
  EXPECT_FALSE(color_near(img, x0, ax.py(78), colors::green, 1, 40));
  EXPECT_FALSE(color_near(img, x0, ax.py(22), colors::green, 1, 40));
  EXPECT_FALSE(color_near(img, ax.px(1), ax.py(62), colors::green, 1, 40));
}

TEST(LinePlot, NaNBreaksTheLine) {
  const auto dir = test::scratch_dir();
  const Axes ax = line_plot(lone({"s", {0, 1, 2, 3}, {50, 50, NAN, 50}, {}, false, colors::blue}),
                            (dir / "a.png").string());
  const cv::Mat img = test::read_png(dir / "a.png");
  EXPECT_TRUE(color_near(img, ax.px(0.5), ax.py(50), colors::blue));
  EXPECT_FALSE(color_near(img, ax.px(1.5), ax.py(50), colors::blue, 2, 40));
  EXPECT_FALSE(color_near(img, ax.px(2.5), ax.py(50), colors::blue, 2, 40));
}

TEST(LinePlot, CategoriesMapToTheirIndex) {
  const auto dir = test::scratch_dir();
  LinePlot p;
  p.x_categories = {"diag 4", "B=8", "orth 16", "full 64"};
  p.series.push_back({"s", {0, 3}, {10, 90}, {}, false, colors::orange});
  const Axes ax = line_plot(p, (dir / "a.png").string());
  EXPECT_DOUBLE_EQ(ax.x_lo, -0.5);
  EXPECT_DOUBLE_EQ(ax.x_hi, 3.5);
  const cv::Mat img = test::read_png(dir / "a.png");
  EXPECT_TRUE(color_near(img, ax.px(3), ax.py(90), colors::orange));
  EXPECT_LT(ax.px(0), ax.px(3));
}

TEST(LinePlot, DodgeMovesSeriesApartAtTheSameX) {
  const auto dir = test::scratch_dir();
  LinePlot p;
  p.frame = test::percent_frame();
  p.dodge = 12;
  p.series.push_back({"a", {0, 1}, {50, 50}, {10, 10}, false, colors::blue});
  p.series.push_back({"b", {0, 1}, {50, 50}, {10, 10}, false, colors::vermillion});
  EXPECT_DOUBLE_EQ(series_offset(p, 0), -6);
  EXPECT_DOUBLE_EQ(series_offset(p, 1), 6);
  const Axes ax = line_plot(p, (dir / "a.png").string());
  const cv::Mat img = test::read_png(dir / "a.png");
  // Each error bar is on its own side of x = 0.
  EXPECT_TRUE(color_near(img, ax.px(0) - 6, ax.py(58), colors::blue));
  EXPECT_TRUE(color_near(img, ax.px(0) + 6, ax.py(58), colors::vermillion));
  EXPECT_FALSE(color_near(img, ax.px(0) + 6, ax.py(58), colors::blue, 1, 40));
}

TEST(LinePlot, SameInputSameBytes) {
  const auto dir = test::scratch_dir();
  LinePlot p = two_series();
  p.series[0].err = {5, 6, 7};
  p.series.push_back({"ref", {0, 1, 2}, {40, 50, 60}, {}, true, {}});
  line_plot(p, (dir / "a.png").string());
  line_plot(p, (dir / "b.png").string());
  EXPECT_EQ(test::read_bytes(dir / "a.png"), test::read_bytes(dir / "b.png"));
  p.series[2].y[1] = 51;
  line_plot(p, (dir / "c.png").string());
  EXPECT_NE(test::read_bytes(dir / "a.png"), test::read_bytes(dir / "c.png"));
}

TEST(LinePlot, WritesAtomicallyLeavingNoTemporary) {
  const auto dir = test::scratch_dir();
  line_plot(two_series(), (dir / "a.png").string());
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    ++files;
    EXPECT_EQ(e.path().filename(), "a.png");
  }
  EXPECT_EQ(files, 1);
  EXPECT_THROW(line_plot(two_series(), (dir / "missing" / "a.png").string()), std::runtime_error);
}

TEST(LinePlot, BadInputNamesTheSeriesAndIndex) {
  const auto dir = test::scratch_dir();
  const std::string out = (dir / "a.png").string();
  auto msg = [&](LinePlot p) { return test::invalid_message([&] { line_plot(p, out); }); };

  LinePlot p = two_series();
  p.series[1].y.pop_back();
  EXPECT_EQ(msg(p), "line_plot: series 'low': x has 3 values but y has 2");

  p = two_series();
  p.series[0].x[2] = NAN;
  EXPECT_EQ(msg(p), "line_plot: series 'high': x[2] is NaN");

  p = two_series();
  p.series[0].y[1] = INFINITY;
  EXPECT_EQ(msg(p), "line_plot: series 'high': y[1] is infinite");

  p = two_series();
  p.series[1].err = {1, 2};
  EXPECT_EQ(msg(p), "line_plot: series 'low': err has 2 values but y has 3");

  p = two_series();
  p.series[1].err = {1, -2, 1};
  EXPECT_EQ(msg(p), "line_plot: series 'low': err[1] is negative");

  p = two_series();
  p.series[0].x.clear();
  p.series[0].y.clear();
  EXPECT_EQ(msg(p), "line_plot: series 'high': has no points");

  p = two_series();
  p.series[0].y = {NAN, NAN, NAN};
  EXPECT_EQ(msg(p), "line_plot: series 'high': has no y value that is not NaN");

  p = two_series();
  p.x_categories = {"a", "b"};
  EXPECT_EQ(msg(p), "line_plot: series 'high': x[2] = 2.000000 is not a category index (0..1)");

  p = two_series();
  p.series.clear();
  EXPECT_EQ(msg(p), "line_plot: no series to draw");

  p = two_series();
  p.frame.y_min = 50;
  p.frame.y_max = 10;
  EXPECT_EQ(msg(p), "line_plot: fixed y range is empty or not finite");

  p = two_series();
  p.frame.width = 10;
  EXPECT_EQ(msg(p), "line_plot: image size 10x500 is outside 200x150 .. 8000x8000");
  EXPECT_FALSE(std::filesystem::exists(out));
}

}  // namespace
}  // namespace tess::report
