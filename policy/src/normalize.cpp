// Normalisation statistics and their application.
#include "tess/nn/normalize.hpp"

#include "tess/nn/relative.hpp"

namespace tess::nn {

void Normalizer::apply(Eigen::Ref<Eigen::MatrixXf> x) const {
  x = ((x.colwise() - mean).array().colwise() / scale.array()).matrix();
}

void Normalizer::invert(Eigen::Ref<Eigen::MatrixXf> x) const {
  x = (x.array().colwise() * scale.array()).matrix().colwise() + mean;
}

namespace {
// A dimension that never varies (a fixed gripper axis, say) keeps scale 1 so it maps to 0.
constexpr double kMinScale = 1e-2;

template <class Get>
Normalizer stats(const Dataset& data, Get get) {
  const Eigen::Index dim = get(data.demos.front()).rows();

  Eigen::VectorXd sum = Eigen::VectorXd::Zero(dim), sq = Eigen::VectorXd::Zero(dim);
  double n = 0;
  for (const Demo& d : data.demos) {
    const Eigen::MatrixXd m = get(d).template cast<double>();
    sum += m.rowwise().sum();
    sq += m.array().square().matrix().rowwise().sum();
    n += static_cast<double>(m.cols());
  }
  Normalizer out;
  const Eigen::VectorXd mean = sum / n;
  const Eigen::VectorXd var = (sq / n - mean.cwiseProduct(mean)).cwiseMax(0.0);
  out.mean = mean.cast<float>();
  const Eigen::VectorXd sd =
      var.cwiseSqrt().unaryExpr([](double s) { return s < kMinScale ? 1.0 : s; });
  out.scale = sd.cast<float>();
  return out;
}
}  // namespace

Normalization compute_normalization(const Dataset& data, const PolicyConfig& cfg) {
  Normalization n;
  // (To*F, T) viewed as (F, To*T): one column per token.
  n.obs = stats(data, [&](const Demo& d) {
    Eigen::MatrixXf obs = d.obs;
    make_relative(cfg, obs, d.proprio);
    return Eigen::MatrixXf(
        Eigen::Map<const Eigen::MatrixXf>(obs.data(), cfg.obs_dim, obs.size() / cfg.obs_dim));
  });
  n.proprio = stats(data, [](const Demo& d) {
    return Eigen::Map<const Eigen::MatrixXf>(d.proprio.data(), d.proprio.rows(), d.proprio.cols());
  });
  n.action = stats(data, [](const Demo& d) {
    return Eigen::Map<const Eigen::MatrixXf>(d.actions.data(), d.actions.rows(), d.actions.cols());
  });
  return n;
}

}  // namespace tess::nn
