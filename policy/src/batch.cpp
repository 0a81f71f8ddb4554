// Batch assembly: gather, normalise, pad the action chunk, draw noise and time.
#include "tess/nn/batch.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "tess/nn/relative.hpp"
#include "tess/nn/train.hpp"

namespace tess::nn {

void make_condition(const PolicyConfig& cfg, const Normalization& norm, const Eigen::MatrixXf& obs,
                    const Eigen::MatrixXf& proprio, const std::vector<int>& instruction,
                    Condition<float>& c) {
  const Eigen::Index B = obs.cols();
  if (obs.rows() != static_cast<Eigen::Index>(cfg.obs_tokens) * cfg.obs_dim ||
      proprio.cols() != B || proprio.rows() != cfg.proprio_dim)
    throw std::invalid_argument("policy observation: obs is " + std::to_string(obs.rows()) + "x" +
                                std::to_string(obs.cols()) + " and proprio " +
                                std::to_string(proprio.rows()) + "x" +
                                std::to_string(proprio.cols()) + ", expected " +
                                std::to_string(cfg.obs_tokens * cfg.obs_dim) + "xB and " +
                                std::to_string(cfg.proprio_dim) + "xB");
  for (const Eigen::MatrixXf* m : {&obs, &proprio})
    for (Eigen::Index b = 0; b < B; ++b)
      for (Eigen::Index i = 0; i < m->rows(); ++i)
        if (!std::isfinite((*m)(i, b)))
          throw std::invalid_argument(std::string("policy observation: ") +
                                      (m == &obs ? "obs" : "proprio") +
                                      " has a non-finite value at item " + std::to_string(b) +
                                      ", dim " + std::to_string(i));
  c.B = static_cast<int>(B);
  // (To*F, B) and (F, B*To) share one column-major layout: token t of item b is column b*To + t.
  Eigen::MatrixXf raw = obs;
  make_relative(cfg, raw, proprio);
  c.obs = Eigen::Map<const Eigen::MatrixXf>(raw.data(), cfg.obs_dim, B * cfg.obs_tokens);
  norm.obs.apply(c.obs);
  c.proprio = proprio;
  norm.proprio.apply(c.proprio);
  c.instruction = instruction;
}

float sample_time(Rng& rng, TimeSampling time) {
  const double u = rng.uniform();
  return static_cast<float>(time == TimeSampling::Beta ? std::pow(u, 1.0 / 1.5) : u);
}

FlowBatch<float>& BatchBuilder::build(const Dataset& data, const std::vector<Window>& picked,
                                      Rng& rng, TimeSampling time, const Eigen::MatrixXf* obs) {
  const int B = static_cast<int>(picked.size()), Hc = cfg_.chunk, A = cfg_.action_dim;
  obs_.resize(static_cast<Eigen::Index>(cfg_.obs_tokens) * cfg_.obs_dim, B);
  if (obs && (obs->rows() != obs_.rows() || obs->cols() != B))
    throw std::invalid_argument("batch: the observations given are " + std::to_string(obs->rows()) +
                                "x" + std::to_string(obs->cols()) + ", the batch needs " +
                                std::to_string(obs_.rows()) + "x" + std::to_string(B));
  proprio_.resize(cfg_.proprio_dim, B);
  instruction_.clear();
  fb_.actions.resize(A, static_cast<Eigen::Index>(B) * Hc);
  for (int b = 0; b < B; ++b) {
    const Demo& d = data.demos[static_cast<size_t>(picked[static_cast<size_t>(b)].demo)];
    const int s = picked[static_cast<size_t>(b)].start, T = d.steps();
    obs_.col(b) = obs ? obs->col(b) : d.obs.col(s);
    proprio_.col(b) = d.proprio.col(s);
    instruction_.insert(instruction_.end(), d.instruction.begin(), d.instruction.end());
    for (int k = 0; k < Hc; ++k)
      fb_.actions.col(static_cast<Eigen::Index>(b) * Hc + k) =
          d.actions.col(std::min(s + k, T - 1));
  }
  make_condition(cfg_, norm_, obs_, proprio_, instruction_, fb_.cond);
  norm_.action.apply(fb_.actions);
  fb_.noise.resize(A, static_cast<Eigen::Index>(B) * Hc);
  for (Eigen::Index i = 0; i < fb_.noise.size(); ++i)
    fb_.noise.data()[i] = static_cast<float>(rng.normal());
  fb_.t.resize(B);
  for (int b = 0; b < B; ++b) fb_.t[b] = sample_time(rng, time);
  return fb_;
}

}  // namespace tess::nn
