// Randomly initialised policies for tests and benchmarks: state or rgb mode, with identity
// normalisation (an untrained policy has no dataset to take statistics from).
#pragma once
#include "tess/nn/observation.hpp"
#include "tess/nn/policy.hpp"
#include "tess/nn/rng.hpp"

namespace tess::experiment::test {

inline nn::Normalizer identity(int dim) {
  nn::Normalizer n;
  n.mean = Eigen::VectorXf::Zero(dim);
  n.scale = Eigen::VectorXf::Ones(dim);
  return n;
}

// small: width 32, one Q-Former and one head layer; otherwise the default size.
inline nn::Policy random_policy(nn::PolicyConfig cfg, bool small, std::uint64_t seed) {
  if (small) {
    cfg.width = 32;
    cfg.heads = 2;
    cfg.qformer_layers = 1;
    cfg.head_layers = 1;
    cfg.mlp_ratio = 2;
  }
  nn::Policy p(cfg);
  nn::Rng rng(seed);
  p.model->init(rng);
  p.norm.obs = identity(cfg.obs_dim);
  p.norm.proprio = identity(cfg.proprio_dim);
  // Actions of a random network land around +-1 in data units; 0.3 keeps the robot in reach.
  p.norm.action = identity(cfg.action_dim);
  p.norm.action.scale.setConstant(0.3f);
  return p;
}

inline nn::Policy random_state_policy(int entities, const std::vector<int>& levels, bool small,
                                      std::uint64_t seed) {
  return random_policy(nn::state_config(entities, levels), small, seed);
}

inline nn::Policy random_rgb_policy(const nn::EncoderConfig& enc, const std::vector<int>& levels,
                                    std::uint64_t seed) {
  nn::Policy p = random_policy(nn::rgb_config(nn::FrozenEncoder(enc), levels), true, seed);
  p.encoder = enc;
  return p;
}

}  // namespace tess::experiment::test
