// Windows, end padding, normalisation statistics and batch assembly.
#include <gtest/gtest.h>

#include <map>

#include "synthetic.hpp"
#include "tess/nn/batch.hpp"
#include "tess/nn/train.hpp"

namespace tess::nn {
namespace {

TEST(Data, WindowsCoverEveryStepAndPadWithTheLastAction) {
  const PolicyConfig c = test::small_config(2, 4, {2});
  const Dataset data = test::smooth_demos(c, 2, 5, 1);
  const std::vector<Window> w = windows(data);
  ASSERT_EQ(w.size(), 10u);
  EXPECT_EQ(w[7].demo, 1);
  EXPECT_EQ(w[7].start, 2);
  Normalization identity;
  identity.obs = {Eigen::VectorXf::Zero(4), Eigen::VectorXf::Ones(4)};
  identity.proprio = {Eigen::VectorXf::Zero(9), Eigen::VectorXf::Ones(9)};
  identity.action = {Eigen::VectorXf::Zero(7), Eigen::VectorXf::Ones(7)};
  BatchBuilder builder(c, identity);
  Rng rng(1);
  const FlowBatch<float>& fb = builder.build(data, {w[7]}, rng, TimeSampling::Uniform);
  const Demo& d = data.demos[1];
  for (int k = 0; k < c.chunk; ++k)
    EXPECT_EQ(fb.actions.col(k), d.actions.col(std::min(2 + k, 4))) << "chunk step " << k;
  EXPECT_EQ(fb.cond.proprio.col(0), d.proprio.col(2));
  // Observation column (To*F) becomes To token columns of F features.
  EXPECT_EQ(fb.cond.obs.col(1), d.obs.col(2).segment(4, 4));
  EXPECT_EQ(fb.cond.instruction, d.instruction);
  EXPECT_GE(fb.t[0], 0.0f);
  EXPECT_LT(fb.t[0], 1.0f);
}

TEST(Data, StageStartsAreTheFirstStepAndEveryReleaseBeforeAnotherGrasp) {
  const PolicyConfig c = test::small_config(2, 4, {2});
  Demo d = test::smooth_demos(c, 1, 14, 1).demos[0];
  // Grasps at 2, 7 and 12; releases at 5 and 9 start stages, the last one at 13 ends the task.
  const float grip[14] = {-1, -1, 1, 1, 1, -1, -1, 0.5f, 1, -0.5f, -1, -1, 1, -1};
  for (int t = 0; t < 14; ++t) d.actions(6, t) = grip[t];
  EXPECT_EQ(stage_starts(d), (std::vector<int>{0, 5, 9}));
  EXPECT_EQ(stage_starts(d, true), (std::vector<int>{0, 2, 5, 7, 9, 12}));  // and every grasp
  d.actions.row(6).setConstant(1.0f);                                       // never lets go
  EXPECT_EQ(stage_starts(d), (std::vector<int>{0}));
}

TEST(Data, StageStartWindowsTakeEachStepOnce) {
  const PolicyConfig c = test::small_config(2, 4, {2});
  Dataset data = test::smooth_demos(c, 2, 10, 1);
  const float grip[10] = {
      -1, 1, -1, -1, 1, 1, 1, 1, 1, -1};  // stages start at 0 and 2 (release before the grasp at 4)
  for (Demo& d : data.demos)
    for (int t = 0; t < 10; ++t) d.actions(6, t) = grip[t];
  std::vector<std::pair<int, int>> got;
  for (const Window& w : stage_start_windows(data, 3)) got.push_back({w.demo, w.start});
  const std::vector<std::pair<int, int>> want = {{0, 0}, {0, 1}, {0, 2}, {0, 3}, {0, 4},
                                                 {1, 0}, {1, 1}, {1, 2}, {1, 3}, {1, 4}};
  EXPECT_EQ(got, want);
}

TEST(Data, ADemosStagesShareTheStartWindowsDraws) {
  const PolicyConfig c = test::small_config(2, 4, {2});
  Dataset data = test::smooth_demos(c, 2, 10, 1);
  const float two_stages[10] = {-1, 1, -1, -1, 1, 1, 1, 1, 1, -1};  // stages start at 0 and 2
  for (int t = 0; t < 10; ++t) data.demos[0].actions(6, t) = two_stages[t];
  data.demos[1].actions.row(6).setConstant(1.0f);  // one stage, starting at 0
  std::map<std::pair<int, int>, int> draws;
  for (const Window& w : extra_start_windows(data, 2, 6)) ++draws[{w.demo, w.start}];
  // 6 draws in all: demo 0's two stages 3 each (2 extra), demo 1's one stage 6 (5 extra).
  const std::map<std::pair<int, int>, int> want = {{{0, 0}, 2}, {{0, 1}, 2}, {{0, 2}, 2},
                                                   {{0, 3}, 2}, {{1, 0}, 5}, {{1, 1}, 5}};
  EXPECT_EQ(draws, want);
  EXPECT_TRUE(extra_start_windows(data, 2, 1).empty());
  // With the grasps (at 1 and 4) demo 0 has four starts, 0, 1, 2 and 4, drawn 2 times each.
  draws.clear();
  for (const Window& w : extra_start_windows(data, 2, 6, true)) ++draws[{w.demo, w.start}];
  const std::map<std::pair<int, int>, int> with_grasps = {{{0, 0}, 1}, {{0, 1}, 1}, {{0, 2}, 1},
                                                          {{0, 3}, 1}, {{0, 4}, 1}, {{0, 5}, 1},
                                                          {{1, 0}, 5}, {{1, 1}, 5}};
  EXPECT_EQ(draws, with_grasps);
}

TEST(Data, NormalisationStatistics) {
  const PolicyConfig c = test::small_config(2, 4, {2});
  Dataset data = test::smooth_demos(c, 2, 6, 2);
  for (Demo& d : data.demos) d.actions.row(6).setConstant(0.25f);  // a dimension that never varies
  const Normalization n = compute_normalization(data, c);
  double sum = 0;
  for (const Demo& d : data.demos) sum += d.actions.row(0).cast<double>().sum();
  EXPECT_NEAR(n.action.mean[0], sum / 12, 1e-6);
  EXPECT_NEAR(n.action.mean[6], 0.25, 1e-7);
  EXPECT_EQ(n.action.scale[6], 1.0f);
  EXPECT_EQ(n.obs.dim(), c.obs_dim);  // pooled over the tokens
  Eigen::MatrixXf a = data.demos[0].actions;
  n.action.apply(a);
  n.action.invert(a);
  EXPECT_LT((a - data.demos[0].actions).cwiseAbs().maxCoeff(), 1e-6f);
}

TEST(Data, BetaTimeLeansTowardTheData) {
  Rng rng(3);
  double mean = 0;
  for (int i = 0; i < 20000; ++i) mean += sample_time(rng, TimeSampling::Beta);
  EXPECT_NEAR(mean / 20000, 0.6, 0.01);  // Beta(1.5, 1) has mean 1.5 / 2.5
}

}  // namespace
}  // namespace tess::nn
