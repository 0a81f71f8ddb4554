// Euler / Heun integration of the flow, with the conditioning encoded once per chunk.
#include "tess/nn/sampler.hpp"

#include <cmath>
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

// c's B items told their own instruction (block 0), then, block by block, each slot s of more
// than one level told (own + shift) % levels_s for shift 1 .. levels_s - 1: item b of block k is
// item k*B + b, its chunk columns k*B*Hc + b*Hc ...
struct GuidedCondition {
  Condition<float> cond;
  std::vector<int> block_slot;  // the slot that blocks 1.. change
};

GuidedCondition guided_condition(const Condition<float>& c, const PolicyConfig& cfg) {
  GuidedCondition g;
  const int Sl = cfg.slots();
  for (int s = 0; s < Sl; ++s)
    for (int shift = 1; shift < cfg.levels[static_cast<size_t>(s)]; ++shift)
      g.block_slot.push_back(s);
  const int K = 1 + static_cast<int>(g.block_slot.size());
  Condition<float>& e = g.cond;
  e.B = K * c.B;
  e.obs = c.obs.replicate(1, K);
  for (int k = 0; k < K; ++k)
    e.obs_mask.insert(e.obs_mask.end(), c.obs_mask.begin(), c.obs_mask.end());
  e.proprio = c.proprio.replicate(1, K);
  e.instruction = c.instruction;
  std::vector<int> shift(static_cast<size_t>(Sl), 0);
  for (int s : g.block_slot) {
    const int L = cfg.levels[static_cast<size_t>(s)], by = ++shift[static_cast<size_t>(s)];
    for (int b = 0; b < c.B; ++b)
      for (int j = 0; j < Sl; ++j) {
        const int own = c.instruction[static_cast<size_t>(b * Sl + j)];
        e.instruction.push_back(j == s ? (own + by) % L : own);
      }
  }
  return g;
}

// The guided velocity at x (A, n) from the velocities V (A, K*n) of a guided condition's blocks.
void guide(const Eigen::MatrixXf& V, const std::vector<int>& block_slot, const PolicyConfig& cfg,
           double w, Eigen::MatrixXf& v) {
  const Eigen::Index n = V.cols() / (1 + static_cast<Eigen::Index>(block_slot.size()));
  v = V.leftCols(n);
  Eigen::MatrixXf push = Eigen::MatrixXf::Zero(v.rows(), n), mean;
  for (size_t k = 0; k < block_slot.size(); ++k) {
    const int s = block_slot[k];
    if (k == 0 || block_slot[k - 1] != s) mean = v;
    mean += V.middleCols(static_cast<Eigen::Index>(k + 1) * n, n);
    if (k + 1 == block_slot.size() || block_slot[k + 1] != s)
      push += v - mean / static_cast<float>(cfg.levels[static_cast<size_t>(s)]);
  }
  v += static_cast<float>(w - 1) * push;
}

}  // namespace

void integrate_flow(Model<float>& m, const Condition<float>& c, Eigen::MatrixXf& x,
                    const SampleOptions& opts) {
  const bool guided = opts.guidance != 1;
  GuidedCondition g;
  if (guided) g = guided_condition(c, m.config());
  const int K = 1 + static_cast<int>(g.block_slot.size());
  m.condition(guided ? g.cond : c);
  Eigen::MatrixXf v, v2, xp, V;
  const float dt = 1.0f / static_cast<float>(opts.steps);
  Eigen::VectorXf t(static_cast<Eigen::Index>(K) * c.B);
  auto velocity = [&](const Eigen::MatrixXf& at, Eigen::MatrixXf& out) {
    if (!guided) return m.velocity(at, t, out);
    m.velocity(at.replicate(1, K), t, V);
    guide(V, g.block_slot, m.config(), opts.guidance, out);
  };
  for (int k = 0; k < opts.steps; ++k) {
    t.setConstant(static_cast<float>(k) * dt);
    velocity(x, v);
    if (opts.heun) {
      xp = x + dt * v;
      t.setConstant(static_cast<float>(k + 1) * dt);
      velocity(xp, v2);
      x += (0.5f * dt) * (v + v2);
    } else {
      x += dt * v;
    }
  }
}

Eigen::MatrixXf sample_chunk(Policy& policy, const Eigen::MatrixXf& obs,
                             const Eigen::MatrixXf& proprio, const std::vector<int>& instruction,
                             Rng& rng, const SampleOptions& opts) {
  if (opts.steps < 1)
    throw std::invalid_argument("sample: steps must be >= 1, got " + std::to_string(opts.steps));
  if (opts.threads < 1)
    throw std::invalid_argument("sample: threads must be >= 1, got " +
                                std::to_string(opts.threads));
  if (!(opts.guidance >= 0) || !std::isfinite(opts.guidance))
    throw std::invalid_argument("sample: guidance must be finite and >= 0, got " +
                                std::to_string(opts.guidance));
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
    integrate_flow(*policy.model, c, x, opts);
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
        integrate_flow(m, cs, xs, opts);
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
