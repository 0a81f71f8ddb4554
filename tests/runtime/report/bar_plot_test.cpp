// bar_plot: bars reach their values from zero, error bars and reference markers sit where
// the layout says, bad series are named.
#include "tess/report/bar_plot.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "image_check.hpp"

namespace tess::report {
namespace {

BarPlot two_groups() {
  BarPlot p;
  p.frame = test::percent_frame();
  p.categories = {"Cov4", "Cov9"};
  p.series.push_back({"ID", {80, 40}, {}, {}, colors::blue});
  p.series.push_back({"OOD", {20, 60}, {10, 5}, {NAN, 30}, colors::green});
  return p;
}

TEST(BarPlot, BarsRiseFromZeroToTheirValue) {
  const auto dir = test::scratch_dir();
  const BarLayout lay = bar_plot(two_groups(), (dir / "a.png").string());
  const cv::Mat img = test::read_png(dir / "a.png");
  const Axes& ax = lay.axes;
  const double id0 = lay.bar_center(0, 0), ood0 = lay.bar_center(0, 1);
  EXPECT_LT(id0, ood0);
  EXPECT_LT(ood0, lay.bar_center(1, 0));
  EXPECT_TRUE(test::near(test::pixel(img, id0, ax.py(5)), colors::blue));
  EXPECT_TRUE(test::near(test::pixel(img, id0, ax.py(75)), colors::blue));
  EXPECT_FALSE(test::near(test::pixel(img, id0, ax.py(85)), colors::blue, 40));
  // Off the error bar's line, the OOD bar of Cov4 ends at 20.
  const double side = ood0 + lay.bar_width / 3;
  EXPECT_TRUE(test::near(test::pixel(img, side, ax.py(17)), colors::green));
  EXPECT_FALSE(test::near(test::pixel(img, side, ax.py(23)), colors::green, 40));
}

TEST(BarPlot, ErrorBarsAndReferenceMarkers) {
  const auto dir = test::scratch_dir();
  const BarLayout lay = bar_plot(two_groups(), (dir / "a.png").string());
  const cv::Mat img = test::read_png(dir / "a.png");
  const Axes& ax = lay.axes;
  const Color err{51, 51, 51};
  const double c = lay.bar_center(0, 1);
  EXPECT_TRUE(test::color_near(img, c, ax.py(27), err, 1, 20));
  EXPECT_FALSE(test::color_near(img, c, ax.py(33), err, 1, 40));
  // Reference at 30 on Cov9's OOD bar, black across the bar.
  const double r = lay.bar_center(1, 1) + lay.bar_width / 3;
  EXPECT_TRUE(test::color_near(img, r, ax.py(30), colors::black, 1, 30));
  EXPECT_FALSE(test::color_near(img, lay.bar_center(0, 1) + lay.bar_width / 3, ax.py(30),
                                colors::black, 1, 60));
}

TEST(BarPlot, BadInputNamesTheSeries) {
  const auto dir = test::scratch_dir();
  auto msg = [&](const BarPlot& p) {
    return test::invalid_message([&] { bar_plot(p, (dir / "a.png").string()); });
  };
  BarPlot p = two_groups();
  p.series[1].values.push_back(3);
  EXPECT_EQ(msg(p), "bar_plot: series 'OOD': values has 3 values but there are 2 categories");
  p = two_groups();
  p.series[0].err = {1, NAN};
  EXPECT_EQ(msg(p), "bar_plot: series 'ID': err[1] is NaN but values[1] is not");
  p = two_groups();
  p.series[1].reference = {1, INFINITY};
  EXPECT_EQ(msg(p), "bar_plot: series 'OOD': reference[1] is infinite");
  p = two_groups();
  p.categories.clear();
  EXPECT_EQ(msg(p), "bar_plot: no categories");
}

}  // namespace
}  // namespace tess::report
