// grid_plot: cells take the scale colour of their value, NaN cells the "not evaluated" grey,
// marked cells an outline; values outside the scale are rejected with their index.
#include "tess/report/grid_plot.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "image_check.hpp"

namespace tess::report {
namespace {

GridPlot small_grid() {
  GridPlot p;
  p.title = "per tuple";
  p.rows = {"cube / mug", "cube / bin"};
  p.cols = {"red", "green", "blue"};
  p.values = {{0, 50, NAN}, {100, 25, 75}};
  p.marked = {{true, false, false}, {false, false, false}};
  return p;
}

// A point inside the cell, off its printed value and its outline.
std::pair<double, double> probe(const Rect& k) { return {k.x + k.w * 0.15, k.y + k.h * 0.5}; }

TEST(GridPlot, CellsTakeTheirValuesColour) {
  const auto dir = test::scratch_dir();
  const GridPlot p = small_grid();
  const GridLayout lay = grid_plot(p, (dir / "a.png").string());
  const cv::Mat img = test::read_png(dir / "a.png");
  EXPECT_EQ(img.cols, 800);
  for (int r = 0; r < 2; ++r) {
    for (int c = 0; c < 3; ++c) {
      const auto [x, y] = probe(lay.cell(r, c));
      const double v = p.values[r][c];
      const Color want = std::isnan(v) ? colors::not_evaluated : scale_color(v, 0, 100);
      EXPECT_TRUE(test::near(test::pixel(img, x, y), want, 3))
          << r << "," << c << " got " << test::str(test::pixel(img, x, y)) << " want "
          << test::str(want);
    }
  }
  // The scale's ends differ and the colour bar runs from lo (bottom) to hi (top).
  EXPECT_FALSE(test::near(scale_color(0, 0, 100), scale_color(100, 0, 100), 60));
  const Rect& bar = lay.colorbar;
  EXPECT_TRUE(test::near(test::pixel(img, bar.x + bar.w / 2.0, bar.y + bar.h - 3),
                         scale_color(0, 0, 100), 12));
  EXPECT_TRUE(
      test::near(test::pixel(img, bar.x + bar.w / 2.0, bar.y + 3), scale_color(100, 0, 100), 12));
}

TEST(GridPlot, MarkedCellsAreOutlined) {
  const auto dir = test::scratch_dir();
  const GridLayout lay = grid_plot(small_grid(), (dir / "a.png").string());
  const cv::Mat img = test::read_png(dir / "a.png");
  const Rect m = lay.cell(0, 0), u = lay.cell(1, 1);
  EXPECT_TRUE(test::color_near(img, m.x + 1, m.y + m.h / 2.0, colors::marked, 1, 20));
  EXPECT_FALSE(test::color_near(img, u.x + 1, u.y + u.h / 2.0, colors::marked, 1, 40));
}

TEST(GridPlot, ValuesOutsideTheScaleAndBadShapesAreNamed) {
  const auto dir = test::scratch_dir();
  auto msg = [&](const GridPlot& p) {
    return test::invalid_message([&] { grid_plot(p, (dir / "a.png").string()); });
  };
  GridPlot p = small_grid();
  p.values[1][2] = 120;
  EXPECT_EQ(msg(p), "grid_plot: values[1][2] = 120 is outside [0, 100]");
  p = small_grid();
  p.values[0].pop_back();
  EXPECT_EQ(msg(p), "grid_plot: values[0] has 2 cells but there are 3 columns");
  p = small_grid();
  p.values.pop_back();
  EXPECT_EQ(msg(p), "grid_plot: values has 1 rows but there are 2 row labels");
  p = small_grid();
  p.values[0][1] = -INFINITY;
  EXPECT_EQ(msg(p), "grid_plot: values[0][1] is infinite");
  p = small_grid();
  p.marked[1] = {true};
  EXPECT_EQ(msg(p), "grid_plot: marked[1] has 1 cells but there are 3 columns");
}

TEST(GridPlot, SameInputSameBytes) {
  const auto dir = test::scratch_dir();
  grid_plot(small_grid(), (dir / "a.png").string());
  grid_plot(small_grid(), (dir / "b.png").string());
  EXPECT_EQ(test::read_bytes(dir / "a.png"), test::read_bytes(dir / "b.png"));
}

}  // namespace
}  // namespace tess::report
