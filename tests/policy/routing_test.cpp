// A synthetic compositional task: the instruction token names which of three object tokens to
// move toward. Objects appear in random order, so only the token contents (type one-hot) can
// tell them apart: the Q-Former must route by instruction for the policy to succeed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "tess/nn/sampler.hpp"
#include "tess/nn/train.hpp"

namespace tess::nn {
namespace {

constexpr int kObjects = 3, kSteps = 20;
constexpr double kStepLen = 0.2;  // distance moved by action 1.0 in one step

struct Layout {
  double obj[kObjects][2];  // position of object type k
  int order[kObjects];      // token slot -> object type
  double eef[2];
};

Layout random_layout(Rng& rng) {
  Layout l;
  for (;;) {  // objects at least 0.5 apart, so reaching one is not reaching another
    for (auto& o : l.obj)
      for (double& x : o) x = 2 * rng.uniform() - 1;
    bool apart = true;
    for (int a = 0; a < kObjects; ++a)
      for (int b = a + 1; b < kObjects; ++b)
        apart = apart && std::hypot(l.obj[a][0] - l.obj[b][0], l.obj[a][1] - l.obj[b][1]) > 0.5;
    if (apart) break;
  }
  for (int k = 0; k < kObjects; ++k) l.order[k] = k;
  for (int i = kObjects; i > 1; --i)
    std::swap(l.order[i - 1], l.order[rng.below_modulo(static_cast<uint64_t>(i))]);
  l.eef[0] = 2 * rng.uniform() - 1;
  l.eef[1] = 2 * rng.uniform() - 1;
  return l;
}

// Observation tokens (x, y, one-hot type) in the layout's shuffled order, and the proprio.
void observe(const Layout& l, const double eef[2], Eigen::MatrixXf& obs, Eigen::MatrixXf& proprio,
             int col) {
  for (int slot = 0; slot < kObjects; ++slot) {
    const int k = l.order[slot];
    const int base = slot * (2 + kObjects);
    obs(base, col) = static_cast<float>(l.obj[k][0]);
    obs(base + 1, col) = static_cast<float>(l.obj[k][1]);
    for (int j = 0; j < kObjects; ++j) obs(base + 2 + j, col) = j == k ? 1.0f : 0.0f;
  }
  proprio.col(col).setZero();
  proprio(0, col) = static_cast<float>(eef[0]);
  proprio(1, col) = static_cast<float>(eef[1]);
  proprio(3, col) = 1.0f;  // identity quaternion
}

// The demonstrator: close half the remaining distance each step, at most kStepLen.
void expert_action(const double eef[2], const double target[2], float out[2]) {
  for (int i = 0; i < 2; ++i)
    out[i] = static_cast<float>(std::clamp(0.5 * (target[i] - eef[i]) / kStepLen, -1.0, 1.0));
}

PolicyConfig routing_config() {
  PolicyConfig c;
  c.obs_tokens = kObjects;
  c.obs_dim = 2 + kObjects;
  c.levels = {kObjects};
  c.width = 32;
  c.heads = 2;
  c.qformer_layers = 1;
  c.head_layers = 2;
  c.mlp_ratio = 2;
  c.chunk = 8;
  return c;
}

Dataset make_demos(const PolicyConfig& c, int layouts, Rng& rng) {
  Dataset data;
  for (int n = 0; n < layouts; ++n) {
    const Layout l = random_layout(rng);
    for (int target = 0; target < kObjects; ++target) {
      Demo d;
      d.obs.resize(c.obs_tokens * c.obs_dim, kSteps);
      d.proprio.resize(c.proprio_dim, kSteps);
      d.actions = Eigen::MatrixXf::Zero(c.action_dim, kSteps);
      d.instruction = {target};
      double eef[2] = {l.eef[0], l.eef[1]};
      for (int t = 0; t < kSteps; ++t) {
        observe(l, eef, d.obs, d.proprio, t);
        float a[2];
        expert_action(eef, l.obj[target], a);
        d.actions(0, t) = a[0];
        d.actions(1, t) = a[1];
        eef[0] += kStepLen * a[0];
        eef[1] += kStepLen * a[1];
      }
      data.demos.push_back(std::move(d));
    }
  }
  return data;
}

// Closed loop: sample a chunk, execute its first half, re-plan. Returns the final distance.
double rollout(Policy& p, const Layout& l, int target, Rng& rng) {
  const PolicyConfig& c = p.config;
  double eef[2] = {l.eef[0], l.eef[1]};
  Eigen::MatrixXf obs(c.obs_tokens * c.obs_dim, 1), proprio(c.proprio_dim, 1);
  for (int t = 0; t < kSteps;) {
    observe(l, eef, obs, proprio, 0);
    const Eigen::MatrixXf chunk = sample_chunk(p, obs, proprio, {target}, rng);
    for (int k = 0; k < c.chunk / 2 && t < kSteps; ++k, ++t) {
      eef[0] += kStepLen * chunk(0, k);
      eef[1] += kStepLen * chunk(1, k);
    }
  }
  return std::hypot(eef[0] - l.obj[target][0], eef[1] - l.obj[target][1]);
}

TEST(Routing, QFormerRoutesByInstruction) {
  const PolicyConfig c = routing_config();
  Rng rng(7);
  const Dataset data = make_demos(c, 60, rng);
  TrainOptions o;
  o.steps = 1500;
  o.batch = 64;
  o.lr = 2e-3;
  o.warmup = 50;
  o.seed = 1;
  Policy p = train_policy(data, c, o);
  // New layouts, every instruction: the policy reaches the named object.
  Rng eval(99);
  int reached = 0, total = 0;
  for (int n = 0; n < 20; ++n) {
    const Layout l = random_layout(eval);
    for (int target = 0; target < kObjects; ++target, ++total)
      reached += rollout(p, l, target, eval) < 0.15 ? 1 : 0;
  }
  const double rate = static_cast<double>(reached) / total;
  std::printf("routing: %d of %d goals reached\n", reached, total);
  EXPECT_GE(rate, 0.85) << reached << " of " << total << " reached, last loss " << p.losses.back();
}

}  // namespace
}  // namespace tess::nn
