// Egocentric state tokens: each token's position made relative to the eef (PolicyConfig::
// relative_positions). Training statistics, training batches and sampling all go through here.
#pragma once
#include "tess/base/eigen.hpp"
#include "tess/nn/config.hpp"

namespace tess::nn {

// obs (To*F, B) raw tokens, proprio (P, B) raw: when cfg.relative_positions, subtracts item b's
// eef position (proprio rows 0..2) from rows 0..2 of each of its tokens, in place.
void make_relative(const PolicyConfig& cfg, Eigen::Ref<Eigen::MatrixXf> obs,
                   const Eigen::Ref<const Eigen::MatrixXf>& proprio);

}  // namespace tess::nn
