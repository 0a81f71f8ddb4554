// The policy as an agent: per-episode action queues (or, with temporal ensembling, the chunks
// kept for averaging), one batched flow integration for every episode that needs a chunk,
// per-episode noise streams so the batch never changes an episode.
#include <algorithm>
#include <cmath>
#include <deque>
#include <exception>
#include <stdexcept>
#include <string>

#include "tess/base/seed.hpp"
#include "tess/experiment/evaluate.hpp"
#include "tess/nn/batch.hpp"
#include "tess/nn/sharded.hpp"

namespace tess::experiment {

namespace {

constexpr int kPanel = 4;  // columns per panel of Eigen's float GEMM kernel

void check_normalizer(const nn::Normalizer& n, int dim, const char* what) {
  if (n.dim() != dim || n.scale.size() != dim)
    throw std::invalid_argument(std::string("policy agent: the policy's ") + what +
                                " normalisation has " + std::to_string(n.dim()) +
                                " dims, its config " + std::to_string(dim) +
                                " (an untrained policy?)");
}

class PolicyAgent final : public Agent {
 public:
  PolicyAgent(const nn::Policy& p, const AgentOptions& options)
      : policy_(p.config),
        execute_(options.execute),
        ensemble_(options.ensemble),
        obs_noise_(options.obs_noise),
        obs_jitter_(options.obs_jitter),
        opts_(options.sample) {
    const nn::PolicyConfig& cfg = p.config;
    const nn::SampleOptions& opts = options.sample;
    if (execute_ < 1 || execute_ > cfg.chunk)
      throw std::invalid_argument("policy agent: execute must be in [1, " +
                                  std::to_string(cfg.chunk) + "], got " + std::to_string(execute_));
    if (!std::isfinite(ensemble_))
      throw std::invalid_argument("policy agent: ensemble must be finite");
    if (!(obs_noise_ >= 0) || !(obs_jitter_ >= 0) || !std::isfinite(obs_noise_) ||
        !std::isfinite(obs_jitter_))
      throw std::invalid_argument("policy agent: obs_noise and obs_jitter must be finite, >= 0");
    if (perturbed() && p.encoder)
      throw std::invalid_argument(
          "policy agent: obs_noise and obs_jitter move the entities' positions; a policy on "
          "random patch features reads none");
    if (opts.steps < 1 || opts.threads < 1)
      throw std::invalid_argument("policy agent: sampling steps and threads must be >= 1");
    if (!(opts.guidance >= 0) || !std::isfinite(opts.guidance))
      throw std::invalid_argument("policy agent: guidance must be finite and >= 0");
    check_normalizer(p.norm.obs, cfg.obs_dim, "observation");
    check_normalizer(p.norm.proprio, cfg.proprio_dim, "proprio");
    check_normalizer(p.norm.action, cfg.action_dim, "action");
    if (cfg.proprio_dim != 9 || cfg.action_dim != 7)
      throw std::invalid_argument(
          "policy agent: the simulator gives 9 proprio numbers and takes 7-number actions; "
          "the policy has " +
          std::to_string(cfg.proprio_dim) + " and " + std::to_string(cfg.action_dim));
    const bool ema = opts.use_ema && p.ema.size() == p.model->params().value.size();
    policy_.model->params().value = ema ? p.ema : p.model->params().value;
    policy_.norm = p.norm;
    policy_.encoder = p.encoder;
    if (p.encoder) encoder_ = std::make_unique<nn::FrozenEncoder>(*p.encoder);
    if (p.pose_encoder)
      policy_.pose_encoder =
          std::make_shared<nn::PoseEncoder>(*p.pose_encoder);  // its own activations
    // Parallelism is over episodes (workers, replicas): a GEMM split over threads that another
    // process holds only waits (DEPENDENCIES.md).
    Eigen::setNbThreads(1);
    for (int s = 1; s < opts.threads; ++s) {
      replicas_.push_back(std::make_unique<nn::Model<float>>(cfg));
      replicas_.back()->params().value = policy_.model->params().value;
    }
  }

  bool needs_images() const override {
    return encoder_ != nullptr || policy_.pose_encoder != nullptr;
  }

  void reset(int slot, const std::vector<int>& instruction, std::uint64_t seed) override {
    const nn::PolicyConfig& cfg = policy_.config;
    if (slot < 0)
      throw std::invalid_argument("policy agent: negative slot " + std::to_string(slot));
    if (static_cast<int>(instruction.size()) != cfg.slots())
      throw std::invalid_argument("policy agent: the instruction has " +
                                  std::to_string(instruction.size()) +
                                  " levels, the policy takes " + std::to_string(cfg.slots()));
    for (int k = 0; k < cfg.slots(); ++k)
      if (instruction[k] < 0 || instruction[k] >= cfg.levels[k])
        throw std::invalid_argument("policy agent: instruction slot " + std::to_string(k) +
                                    " has level " + std::to_string(instruction[k]) +
                                    ", the policy knows " + std::to_string(cfg.levels[k]));
    if (slot >= static_cast<int>(episodes_.size()))
      episodes_.resize(static_cast<std::size_t>(slot) + 1);
    Episode& e = episodes_[static_cast<std::size_t>(slot)];
    e = Episode{};
    e.instruction = instruction;
    e.rng = nn::Rng(seed);
    e.started = true;
    if (!perturbed()) return;
    // Its own stream, so the flow noise is the same with and without the perturbation.
    e.perception = nn::Rng(perception_seed(seed));
    e.offset.resize(static_cast<Eigen::Index>(cfg.obs_tokens) * 3);
    for (float& v : e.offset) v = static_cast<float>(obs_noise_ * e.perception.normal());
  }

  std::vector<sim::Action> act(const std::vector<int>& slots,
                               const std::vector<const sim::Observation*>& obs) override {
    if (slots.size() != obs.size())
      throw std::invalid_argument("policy agent: " + std::to_string(slots.size()) + " slots but " +
                                  std::to_string(obs.size()) + " observations");
    std::vector<int> need;  // positions in `slots` that get a new chunk this step
    for (std::size_t k = 0; k < slots.size(); ++k) {
      if (slots[k] < 0 || slots[k] >= static_cast<int>(episodes_.size()) ||
          !episodes_[static_cast<std::size_t>(slots[k])].started)
        throw std::invalid_argument("policy agent: slot " + std::to_string(slots[k]) +
                                    " was never reset");
      if (ensembling() || episodes_[static_cast<std::size_t>(slots[k])].queue.empty())
        need.push_back(static_cast<int>(k));
    }
    if (!need.empty()) plan(slots, obs, need);
    std::vector<sim::Action> out;
    out.reserve(slots.size());
    for (int s : slots) {
      Episode& e = episodes_[static_cast<std::size_t>(s)];
      if (ensembling()) {
        out.push_back(ensembled(e));
        continue;
      }
      out.push_back(e.queue.front());
      e.queue.pop_front();
    }
    return out;
  }

 private:
  // A chunk kept for temporal ensembling: its actions from step `next` on are still ahead.
  struct Kept {
    std::vector<sim::Action> actions;
    std::size_t next = 0;
  };

  struct Episode {
    std::vector<int> instruction;
    nn::Rng rng{0};
    std::deque<sim::Action> queue;  // chunk execution: the actions still to run
    std::deque<Kept> kept;          // temporal ensembling: chunks oldest first
    bool started = false;
    nn::Rng perception{0};   // obs_noise's offsets, then obs_jitter's draws
    Eigen::VectorXf offset;  // 3 per entity
  };

  bool ensembling() const { return ensemble_ >= 0; }
  bool perturbed() const { return obs_noise_ > 0 || obs_jitter_ > 0; }

  // The perception error of AgentOptions on one observation column, in place.
  void perturb(Episode& e, Eigen::Ref<Eigen::VectorXf> tokens) const {
    const int D = policy_.config.obs_dim;
    for (int t = 0; t < policy_.config.obs_tokens; ++t)
      for (int axis = 0; axis < 3; ++axis) {
        tokens(t * D + axis) += e.offset(3 * t + axis);
        if (obs_jitter_ > 0)
          tokens(t * D + axis) += static_cast<float>(obs_jitter_ * e.perception.normal());
      }
  }

  // This step's action from every kept chunk, the i-th oldest weighted exp(-ensemble * i);
  // chunks past their last kept step are dropped.
  sim::Action ensembled(Episode& e) const {
    sim::Action sum{};
    double total = 0, w = 1;
    const double decay = std::exp(-ensemble_);
    for (Kept& k : e.kept) {
      const sim::Action& a = k.actions[k.next++];
      for (std::size_t d = 0; d < sum.size(); ++d) sum[d] += w * a[d];
      total += w;
      w *= decay;
    }
    for (double& x : sum) x /= total;
    while (!e.kept.empty() && e.kept.front().next == e.kept.front().actions.size())
      e.kept.pop_front();
    return sum;
  }

  // One chunk for each episode in `need`, the first execute_ actions of each queued.
  void plan(const std::vector<int>& slots, const std::vector<const sim::Observation*>& obs,
            const std::vector<int>& need) {
    const nn::PolicyConfig& cfg = policy_.config;
    const int B = static_cast<int>(need.size()), Hc = cfg.chunk, A = cfg.action_dim;
    Eigen::MatrixXf o(static_cast<Eigen::Index>(cfg.obs_tokens) * cfg.obs_dim, B),
        pr(cfg.proprio_dim, B);
    std::vector<int> instruction;
    Eigen::MatrixXf x(A, static_cast<Eigen::Index>(B) * Hc);
    for (int b = 0; b < B; ++b) {
      const int k = need[static_cast<std::size_t>(b)];
      Episode& e = episodes_[static_cast<std::size_t>(slots[static_cast<std::size_t>(k)])];
      o.col(b) = observation_tokens(policy_, encoder_.get(), *obs[static_cast<std::size_t>(k)]);
      if (perturbed()) perturb(e, o.col(b));
      pr.col(b) = proprio_tokens(*obs[static_cast<std::size_t>(k)]);
      instruction.insert(instruction.end(), e.instruction.begin(), e.instruction.end());
      // The episode's own noise stream: its chunk is the same whatever shares the batch.
      float* xb = x.data() + static_cast<Eigen::Index>(b) * A * Hc;
      for (int i = 0; i < A * Hc; ++i) xb[i] = static_cast<float>(e.rng.normal());
    }
    // Eigen's GEMM computes a column that falls in the last, partial panel of 4 columns (and a
    // single column, through its matrix-vector kernel) with a different rounding than the rest;
    // padding the batch to a multiple of 4 with copies of its last item keeps every episode's
    // actions the same whatever shares its batch.
    const int padded = (B + kPanel - 1) / kPanel * kPanel;
    if (padded > B) {
      o.conservativeResize(Eigen::NoChange, padded);
      pr.conservativeResize(Eigen::NoChange, padded);
      x.conservativeResize(Eigen::NoChange, static_cast<Eigen::Index>(padded) * Hc);
      const std::vector<int> last(instruction.end() - cfg.slots(), instruction.end());
      for (int b = B; b < padded; ++b) {
        o.col(b) = o.col(B - 1);
        pr.col(b) = pr.col(B - 1);
        x.middleCols(static_cast<Eigen::Index>(b) * Hc, Hc) =
            x.middleCols(static_cast<Eigen::Index>(B - 1) * Hc, Hc);
        instruction.insert(instruction.end(), last.begin(), last.end());
      }
    }
    nn::Condition<float> c;
    nn::make_condition(cfg, policy_.norm, o, pr, instruction, c);
    sample(c, x);
    if (!x.allFinite())
      throw nn::NonFiniteError("policy agent: the sampled action chunk is not finite");
    policy_.norm.action.invert(x);
    x = x.cwiseMax(-1.0f).cwiseMin(1.0f);
    for (int b = 0; b < B; ++b) {
      Episode& e = episodes_[static_cast<std::size_t>(
          slots[static_cast<std::size_t>(need[static_cast<std::size_t>(b)])])];
      std::vector<sim::Action> chunk(static_cast<std::size_t>(execute_));
      for (int j = 0; j < execute_; ++j)
        for (int d = 0; d < A; ++d)
          chunk[static_cast<std::size_t>(j)][static_cast<std::size_t>(d)] =
              x(d, static_cast<Eigen::Index>(b) * Hc + j);
      if (ensembling())
        e.kept.push_back({std::move(chunk), 0});
      else
        e.queue.insert(e.queue.end(), chunk.begin(), chunk.end());
    }
  }

  // The batch split over the model and its replicas, contiguous shards, one OpenMP thread each.
  void sample(const nn::Condition<float>& c, Eigen::MatrixXf& x) {
    const nn::PolicyConfig& cfg = policy_.config;
    // Shards of whole panels, so that sharding does not change the rounding either.
    const int panels = c.B / kPanel, T = std::min(panels, static_cast<int>(replicas_.size()) + 1),
              Hc = cfg.chunk;
    if (T == 1) return nn::integrate_flow(*policy_.model, c, x, opts_);
    std::vector<std::exception_ptr> error(static_cast<std::size_t>(T));
#pragma omp parallel for schedule(static, 1) num_threads(T)
    for (int s = 0; s < T; ++s) {
      try {
        const int b0 = s * panels / T * kPanel, n = (s + 1) * panels / T * kPanel - b0;
        nn::Model<float>& m = s == 0 ? *policy_.model : *replicas_[static_cast<std::size_t>(s - 1)];
        const Eigen::Index c0 = static_cast<Eigen::Index>(b0) * Hc,
                           cn = static_cast<Eigen::Index>(n) * Hc;
        Eigen::MatrixXf xs = x.middleCols(c0, cn);
        nn::Condition<float> cs;
        nn::slice_condition(c, cfg, b0, n, cs);
        nn::integrate_flow(m, cs, xs, opts_);
        x.middleCols(c0, cn) = xs;
      } catch (...) {
        error[static_cast<std::size_t>(s)] = std::current_exception();
      }
    }
    for (const auto& e : error)
      if (e) std::rethrow_exception(e);
  }

  nn::Policy policy_;
  std::unique_ptr<nn::FrozenEncoder> encoder_;
  std::vector<std::unique_ptr<nn::Model<float>>> replicas_;
  int execute_;
  double ensemble_;
  double obs_noise_, obs_jitter_;
  nn::SampleOptions opts_;
  std::vector<Episode> episodes_;  // by slot
};

}  // namespace

std::uint64_t perception_seed(std::uint64_t episode_seed) {
  return base::splitmix64(episode_seed ^ 0x6f62735f6e6f6973ull);  // "obs_nois"
}

std::unique_ptr<Agent> policy_agent(const nn::Policy& policy, int execute, int threads) {
  AgentOptions options;
  options.execute = execute;
  options.sample.threads = threads;
  return policy_agent(policy, options);
}

std::unique_ptr<Agent> policy_agent(const nn::Policy& policy, const AgentOptions& options) {
  return std::make_unique<PolicyAgent>(policy, options);
}

}  // namespace tess::experiment
