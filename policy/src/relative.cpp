// Token positions relative to the eef.
#include "tess/nn/relative.hpp"

#include <stdexcept>
#include <string>

namespace tess::nn {

void make_relative(const PolicyConfig& cfg, Eigen::Ref<Eigen::MatrixXf> obs,
                   const Eigen::Ref<const Eigen::MatrixXf>& proprio) {
  if (!cfg.relative_positions) return;
  if (obs.cols() != proprio.cols() || proprio.rows() < 3 ||
      obs.rows() != static_cast<Eigen::Index>(cfg.obs_tokens) * cfg.obs_dim)
    throw std::invalid_argument("relative positions: obs is " + std::to_string(obs.rows()) + "x" +
                                std::to_string(obs.cols()) + " and proprio " +
                                std::to_string(proprio.rows()) + "x" +
                                std::to_string(proprio.cols()));
  for (Eigen::Index b = 0; b < obs.cols(); ++b)
    for (int t = 0; t < cfg.obs_tokens; ++t)
      obs.col(b).segment(static_cast<Eigen::Index>(t) * cfg.obs_dim, 3) -= proprio.col(b).head(3);
}

}  // namespace tess::nn
