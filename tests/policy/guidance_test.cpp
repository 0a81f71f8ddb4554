// Instruction guidance (SampleOptions::guidance): one Euler step of the guided flow against the
// formula, from the unguided velocities of every instruction it combines.
#include <gtest/gtest.h>

#include "synthetic.hpp"
#include "tess/nn/batch.hpp"
#include "tess/nn/sampler.hpp"
#include "tess/nn/train.hpp"

namespace tess::nn {
namespace {

using test::small_config;
using test::smooth_demos;

// x + v after one Euler step from x: the velocity at t = 0 for instruction `told`.
Eigen::MatrixXf step(Policy& p, const Eigen::MatrixXf& obs, const Eigen::MatrixXf& proprio,
                     const std::vector<int>& told, const Eigen::MatrixXf& x, double guidance) {
  Condition<float> c;
  make_condition(p.config, p.norm, obs, proprio, told, c);
  SampleOptions so;
  so.steps = 1;
  so.guidance = guidance;
  Eigen::MatrixXf out = x;
  integrate_flow(*p.model, c, out, so);
  return out - x;
}

TEST(Guidance, PushesEachSlotAwayFromItsMeanOverLevels) {
  const PolicyConfig c = small_config(2, 4, {3, 2});
  TrainOptions o;
  o.steps = 5;
  o.batch = 4;
  Policy p = train_policy(smooth_demos(c, 4, 6, 2), c, o);
  const int B = 2;
  Eigen::MatrixXf obs = Eigen::MatrixXf::Random(8, B), proprio = Eigen::MatrixXf::Random(9, B);
  const Eigen::MatrixXf x = Eigen::MatrixXf::Random(c.action_dim, B * c.chunk);
  const std::vector<int> own{2, 0, 1, 1};  // item 0 told (2, 0), item 1 (1, 1)

  const Eigen::MatrixXf v = step(p, obs, proprio, own, x, 1);
  Eigen::MatrixXf push = Eigen::MatrixXf::Zero(v.rows(), v.cols());
  for (int s = 0; s < 2; ++s) {
    Eigen::MatrixXf mean = Eigen::MatrixXf::Zero(v.rows(), v.cols());
    for (int level = 0; level < c.levels[s]; ++level) {
      std::vector<int> told = own;
      told[s] = told[2 + s] = level;  // both items told this level of slot s
      const Eigen::MatrixXf vl = step(p, obs, proprio, told, x, 1);
      mean += vl;
    }
    push += v - mean / static_cast<float>(c.levels[s]);
  }
  for (double w : {0.0, 1.5, 3.0}) {
    const Eigen::MatrixXf guided = step(p, obs, proprio, own, x, w);
    const Eigen::MatrixXf expected = v + static_cast<float>(w - 1) * push;
    EXPECT_LT((guided - expected).cwiseAbs().maxCoeff(), 1e-4f) << "guidance " << w;
  }
  EXPECT_GT(push.norm(), 1e-3f);  // the instruction changes the velocity, so the test can fail
  // 1 is the plain policy, bit for bit.
  EXPECT_EQ(step(p, obs, proprio, own, x, 1), v);
}

}  // namespace
}  // namespace tess::nn
