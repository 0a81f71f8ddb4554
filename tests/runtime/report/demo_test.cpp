// Renders every plot kind and a page into build/tests/runtime/report/demo/ with data shaped
// like the experiments', for people to look at; checks each file decodes at its size.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "image_check.hpp"
#include "tess/report/report.hpp"

namespace tess::report {
namespace {

const std::filesystem::path kDir = REPORT_DEMO_DIR;

LinePlot budget_plot() {
  LinePlot p;
  p.frame.title = "pick_place_press: success vs training budget";
  p.frame.x_label = "training set";
  p.frame.y_label = "success (%)";
  p.frame.y_min = 0;
  p.frame.y_max = 100;
  p.x_categories = {"diag 4", "B=6", "B=8", "B=12", "orth 16", "full 64"};
  p.dodge = 5;
  const std::vector<double> x = {0, 1, 2, 3, 4, 5};
  p.series.push_back(
      {"tessera ID", x, {88, 85, 86, 84, 83, 82}, {3, 4, 3.5, 2, 2.5, 1.5}, false, colors::blue});
  p.series.push_back(
      {"tessera OOD", x, {1.5, 9, 28, 55, 72, 80}, {1, 3, 5, 6, 4, 2}, false, colors::vermillion});
  p.series.push_back({"paper ID", x, {83.3, 84.6, 83.6, 80.6, 80.4, NAN}, {}, true, colors::blue});
  p.series.push_back(
      {"paper OOD", x, {0.4, 6.2, 32.4, 64.4, 78.2, NAN}, {}, true, colors::vermillion});
  return p;
}

ScatterPlot seen_pairs_plot() {
  ScatterPlot p;
  p.frame.title = "Seen-pair count vs OOD success (per tuple)";
  p.frame.x_label = "seen pairs of the tuple";
  p.frame.y_label = "OOD success (%)";
  p.frame.y_min = 0;
  p.frame.y_max = 100;
  p.jitter = 0.12;
  p.seed = 7;
  p.mean_line = true;
  p.integer_x = true;
  PointGroup g{"B=8", {}, {}, colors::blue};
  PointGroup h{"orth 16", {}, {}, colors::orange};
  for (int i = 0; i < 56; ++i) {
    const int seen = i % 4;
    g.x.push_back(seen);
    g.y.push_back(std::fmod(seen * 22.0 + (i * 37) % 30, 100.0));
    h.x.push_back(1 + (i % 3));
    h.y.push_back(std::fmod(35.0 + (i % 3) * 18 + (i * 53) % 25, 100.0));
  }
  p.groups = {g, h};
  return p;
}

GridPlot tuple_grid() {
  GridPlot p;
  p.title = "Per-tuple success, orth 16";
  p.x_label = "button";
  p.y_label = "object x receptacle";
  p.height = 640;
  const std::vector<std::string> objects = {"cross", "cube", "cylinder", "milk"};
  const std::vector<std::string> receptacles = {"bin", "mug", "plate", "cup"};
  p.cols = {"red", "green", "blue", "yellow"};
  for (size_t o = 0; o < objects.size(); ++o) {
    for (size_t r = 0; r < receptacles.size(); ++r) {
      p.rows.push_back(objects[o] + " / " + receptacles[r]);
      std::vector<double> row;
      std::vector<bool> marks;
      for (size_t b = 0; b < 4; ++b) {
        const int k = int(o * 16 + r * 4 + b);
        row.push_back(k % 13 == 5 ? NAN : std::fmod(k * 37.0, 101.0));
        marks.push_back((o + r + b) % 4 == 0);
      }
      p.values.push_back(row);
      p.marked.push_back(marks);
    }
  }
  return p;
}

FlowPlot failure_flow() {
  FlowPlot p;
  p.title = "Two-stage task: where 400 OOD episodes end";
  p.column_labels = {"episodes", "first stage", "second stage"};
  p.nodes = {{"all episodes", 0, Color{120, 120, 120}},
             {"first stage failed", 1, colors::orange},
             {"first placement done", 1, colors::sky},
             {"wrong receptacle", 2, colors::purple},
             {"same-receptacle violation", 2, colors::vermillion},
             {"second stage failed", 2, colors::yellow},
             {"success", 2, colors::green}};
  p.links = {{0, 1, 92}, {0, 2, 308}, {2, 3, 31}, {2, 4, 74}, {2, 5, 58}, {2, 6, 145}};
  return p;
}

BarPlot covk_bars() {
  BarPlot p;
  p.frame.title = "Two-stage task: success by (o1, c2) coverage";
  p.frame.x_label = "training set (12 tuples)";
  p.frame.y_label = "success (%)";
  p.frame.y_min = 0;
  p.categories = {"Cov4", "Cov6", "Cov9", "Cov12", "full"};
  p.series.push_back(
      {"ID", {41, 33, 35, 30, 38}, {3, 6, 1, 2, 1}, {39.7, 30.6, 34.4, 31.7, 37.4}, colors::blue});
  p.series.push_back({"OOD",
                      {2, 9, 15, 21, NAN},
                      {1, 1.5, 0.5, 3, NAN},
                      {1.25, 7.2, 16.1, 18.5, NAN},
                      colors::vermillion});
  p.show_values = true;
  return p;
}

TEST(ReportDemo, RendersEveryPlotKind) {
  std::filesystem::create_directories(kDir);
  line_plot(budget_plot(), (kDir / "success_vs_budget.png").string());
  scatter_plot(seen_pairs_plot(), (kDir / "seen_pairs.png").string());
  grid_plot(tuple_grid(), (kDir / "tuple_grid.png").string());
  flow_plot(failure_flow(), (kDir / "failure_flow.png").string());
  bar_plot(covk_bars(), (kDir / "covk_bars.png").string());

  write_csv((kDir / "budget.csv").string(), {"set", "split", "success", "sem"},
            {{"diag 4", "id", "88", "3"}, {"diag 4", "ood", "1.5", "1"}});
  Page page("tessera demo report");
  page.heading("Success vs budget");
  page.paragraph("Dashed lines are the paper's published numbers <for comparison>.");
  page.image((kDir / "success_vs_budget.png").string(), "ID and OOD success, +-1 s.e.");
  page.table({"set", "split", "success", "sem"},
             {{"diag 4", "id", "88", "3"}, {"diag 4", "ood", "1.5", "1"}}, "budget.csv");
  page.heading("Other plots");
  for (const char* f : {"seen_pairs.png", "tuple_grid.png", "failure_flow.png", "covk_bars.png"}) {
    page.image(f, f);
  }
  page.heading("Videos");
  page.links({{"cube / mug / red, trial 0", "videos/cube_mug_red_0.mp4"}});
  page.write((kDir / "index.html").string());

  for (const char* f :
       {"success_vs_budget.png", "seen_pairs.png", "failure_flow.png", "covk_bars.png"}) {
    const cv::Mat img = test::read_png(kDir / f);
    EXPECT_EQ(img.cols, 800) << f;
    EXPECT_EQ(img.rows, 500) << f;
  }
  EXPECT_EQ(test::read_png(kDir / "tuple_grid.png").rows, 640);
}

// Harder layouts: numeric x with a reference, crowded long category labels, a zero-count
// flow node, a small image.
TEST(ReportDemo, RendersHardLayouts) {
  std::filesystem::create_directories(kDir);
  LinePlot demos;
  demos.frame.title = "Finetuning the diagonal-pretrained policy: OOD success vs demos";
  demos.frame.x_label = "finetuning demos";
  demos.frame.y_label = "OOD success (%)";
  const std::vector<double> n = {64, 128, 256, 512};
  demos.series.push_back(
      {.name = "full, tessera", .x = n, .y = {50, 61, 66, 70}, .err = {4, 3, 2, 2}});
  demos.series.push_back(
      {.name = "full, paper", .x = n, .y = {57.7, 68.4, 71.3, 73.1}, .reference = true});
  demos.series.push_back({.name = "scratch", .x = n, .y = {12, 25, 41, 55}, .err = {3, 3, 4, 2}});
  line_plot(demos, (kDir / "hard_numeric_x.png").string());

  LinePlot crowded;
  crowded.frame.title = "crowded categories";
  crowded.frame.width = 520;
  crowded.frame.height = 320;
  for (int i = 0; i < 9; ++i) crowded.x_categories.push_back("random B=" + std::to_string(4 + i));
  Series s{.name = "s"};
  for (int i = 0; i < 9; ++i) {
    s.x.push_back(i);
    s.y.push_back(10.0 * i);
  }
  crowded.series.push_back(s);
  line_plot(crowded, (kDir / "hard_crowded.png").string());

  FlowPlot flow = failure_flow();
  flow.title = "no same-receptacle violations";
  flow.links[3].count = 0;
  flow.width = 640;
  flow.height = 360;
  flow_plot(flow, (kDir / "hard_flow_zero.png").string());

  for (const char* f : {"hard_numeric_x.png", "hard_crowded.png", "hard_flow_zero.png"}) {
    EXPECT_FALSE(test::read_png(kDir / f).empty()) << f;
  }
}

}  // namespace
}  // namespace tess::report
