// Per-dimension affine normalisation of observations, proprio and actions; its statistics are
// computed from the training set once and travel in the checkpoint.
#pragma once
#include "tess/nn/data.hpp"

namespace tess::nn {

struct Normalizer {
  Eigen::VectorXf mean;   // (dim)
  Eigen::VectorXf scale;  // (dim) standard deviation, floored so constant dimensions stay finite

  // x (dim, N) -> (x - mean) / scale
  void apply(Eigen::Ref<Eigen::MatrixXf> x) const;
  // the inverse, x * scale + mean
  void invert(Eigen::Ref<Eigen::MatrixXf> x) const;
  int dim() const { return static_cast<int>(mean.size()); }
};

struct Normalization {
  Normalizer obs, proprio, action;
};

// Mean and standard deviation over every step of every demo, accumulated in double. Observation
// statistics are per feature, pooled over the tokens, so that token-specific content such as the
// encoder's position and camera embeddings survives normalisation.
Normalization compute_normalization(const Dataset& data, const PolicyConfig& cfg);

}  // namespace tess::nn
