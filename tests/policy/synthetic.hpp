// Small synthetic datasets for the policy tests: smooth action sequences that the observation
// and instruction determine.
#pragma once
#include <cmath>

#include "tess/nn/data.hpp"
#include "tess/nn/rng.hpp"
#include "tess/nn/train.hpp"

namespace tess::nn::test {

inline PolicyConfig small_config(int obs_tokens, int obs_dim, std::vector<int> levels) {
  PolicyConfig c;
  c.obs_tokens = obs_tokens;
  c.obs_dim = obs_dim;
  c.levels = std::move(levels);
  c.width = 32;
  c.heads = 2;
  c.qformer_layers = 1;
  c.head_layers = 2;
  c.mlp_ratio = 2;
  return c;
}

// `demos` demos of T steps; demo d follows its own smooth curves, and the observation carries the
// demo's phase (step / T) and identity, so each window's action chunk is a function of its inputs.
inline Dataset smooth_demos(const PolicyConfig& c, int demos, int T, uint64_t seed) {
  Rng rng(seed);
  Dataset data;
  for (int d = 0; d < demos; ++d) {
    Demo demo;
    demo.obs = Eigen::MatrixXf::Zero(c.obs_tokens * c.obs_dim, T);
    demo.proprio = Eigen::MatrixXf::Zero(c.proprio_dim, T);
    demo.actions.resize(c.action_dim, T);
    std::vector<double> freq(c.action_dim), phase(c.action_dim);
    for (int a = 0; a < c.action_dim; ++a) {
      freq[a] = 0.5 + rng.uniform();
      phase[a] = 6.28 * rng.uniform();
    }
    for (int t = 0; t < T; ++t) {
      const double s = static_cast<double>(t) / T;
      demo.obs(0, t) = static_cast<float>(s);
      demo.obs(1, t) = static_cast<float>(d);
      for (int i = 2; i < demo.obs.rows(); ++i)
        demo.obs(i, t) = static_cast<float>(std::sin(i * s + d));
      for (int i = 0; i < c.proprio_dim; ++i)
        demo.proprio(i, t) = static_cast<float>(std::cos(i + 3 * s));
      for (int a = 0; a < c.action_dim; ++a)
        demo.actions(a, t) = static_cast<float>(0.8 * std::sin(freq[a] * 6 * s + phase[a]));
    }
    for (int slot = 0; slot < c.slots(); ++slot)
      demo.instruction.push_back((d + slot) % c.levels[slot]);
    data.demos.push_back(std::move(demo));
  }
  return data;
}

// The schedule a dataset of a few such demos is learnt with.
inline TrainOptions tiny_schedule(int steps) {
  TrainOptions o;
  o.steps = steps;
  o.batch = 48;
  o.lr = 2e-3;
  o.warmup = 50;
  o.seed = 3;
  return o;
}

}  // namespace tess::nn::test
