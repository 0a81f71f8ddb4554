// Euler / Heun integration of the flow, with the conditioning encoded once per chunk.
#include "tess/nn/sampler.hpp"

#include <exception>
#include <memory>
#include <stdexcept>
#include <utility>

#include "tess/nn/batch.hpp"
#include "tess/nn/sharded.hpp"

namespace tess::nn {

namespace {
// Swaps the EMA weights in for the duration of a call and back out, even on an exception.
class EmaSwap {
 public:
  EmaSwap(Policy& p, bool on) : p_(p), on_(on && p.ema.size() == p.model->params().value.size()) {
    if (on_) std::swap(p_.model->params().value, p_.ema);
  }
  ~EmaSwap() {
    if (on_) std::swap(p_.model->params().value, p_.ema);
  }
  EmaSwap(const EmaSwap&) = delete;
  EmaSwap& operator=(const EmaSwap&) = delete;

 private:
  Policy& p_;
  bool on_;
};
}  // namespace

namespace {
// Integrates x from t = 0 to 1 in place with m's velocity field for the conditioning c.
void integrate(Model<float>& m, const Condition<float>& c, Eigen::MatrixXf& x,
               const SampleOptions& opts) {
  m.condition(c);
  Eigen::MatrixXf v, v2, xp;
  const float dt = 1.0f / static_cast<float>(opts.steps);
  Eigen::VectorXf t(c.B);
  for (int k = 0; k < opts.steps; ++k) {
    t.setConstant(static_cast<float>(k) * dt);
    m.velocity(x, t, v);
    if (opts.heun) {
      xp = x + dt * v;
      t.setConstant(static_cast<float>(k + 1) * dt);
      m.velocity(xp, t, v2);
      x += (0.5f * dt) * (v + v2);
    } else {
      x += dt * v;
    }
  }
}

}  // namespace

Eigen::MatrixXf sample_chunk(Policy& policy, const Eigen::MatrixXf& obs,
                             const Eigen::MatrixXf& proprio, const std::vector<int>& instruction,
                             Rng& rng, const SampleOptions& opts) {
  if (opts.steps < 1)
    throw std::invalid_argument("sample: steps must be >= 1, got " + std::to_string(opts.steps));
  if (opts.threads < 1)
    throw std::invalid_argument("sample: threads must be >= 1, got " +
                                std::to_string(opts.threads));
  const PolicyConfig& cfg = policy.config;
  EmaSwap swap(policy, opts.use_ema);
  Condition<float> c;
  make_condition(cfg, policy.norm, obs, proprio, instruction, c);
  const int B = c.B, Hc = cfg.chunk;
  // The noise is drawn here, whole, so that the result does not depend on the thread count.
  Eigen::MatrixXf x(cfg.action_dim, static_cast<Eigen::Index>(B) * Hc);
  for (Eigen::Index i = 0; i < x.size(); ++i) x.data()[i] = static_cast<float>(rng.normal());
  const int T = B >= opts.threads ? opts.threads : 1;
  if (T == 1) {
    integrate(*policy.model, c, x, opts);
  } else {
    std::vector<std::unique_ptr<Model<float>>> replicas;
    for (int s = 1; s < T; ++s) {
      replicas.push_back(std::make_unique<Model<float>>(cfg));
      replicas.back()->params().value = policy.model->params().value;
    }
    std::vector<std::exception_ptr> error(static_cast<size_t>(T));
#pragma omp parallel for schedule(static, 1) num_threads(T)
    for (int s = 0; s < T; ++s) {
      try {
        const int b0 = s * B / T, n = (s + 1) * B / T - b0;
        Model<float>& m = s == 0 ? *policy.model : *replicas[static_cast<size_t>(s - 1)];
        Eigen::MatrixXf xs =
            x.middleCols(static_cast<Eigen::Index>(b0) * Hc, static_cast<Eigen::Index>(n) * Hc);
        Condition<float> cs;
        slice_condition(c, cfg, b0, n, cs);
        integrate(m, cs, xs, opts);
        x.middleCols(static_cast<Eigen::Index>(b0) * Hc, static_cast<Eigen::Index>(n) * Hc) = xs;
      } catch (...) {
        error[static_cast<size_t>(s)] = std::current_exception();
      }
    }
    for (const auto& e : error)
      if (e) std::rethrow_exception(e);
  }
  if (!x.allFinite()) throw NonFiniteError("sample: the integrated action chunk is not finite");
  policy.norm.action.invert(x);
  return x.cwiseMax(-1.0f).cwiseMin(1.0f);
}

}  // namespace tess::nn
