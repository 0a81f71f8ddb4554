// The training loop: windows in a seeded shuffled order, flow noise and time, AdamW updates,
// NaN/Inf located by layer and step, and checkpoints of all of that to resume from.
#include "tess/nn/train.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "tess/base/seed.hpp"
#include "tess/nn/batch.hpp"
#include "tess/nn/checkpoint.hpp"
#include "tess/nn/sharded.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace tess::nn {

void set_threads(int threads) {
  if (threads < 1)
    throw std::invalid_argument("policy: threads must be at least 1, got " +
                                std::to_string(threads));
#ifdef _OPENMP
  omp_set_num_threads(threads);
#endif
  // Threads split the batch (ShardedGradient, sample_chunk); GEMMs stay single-threaded, since a
  // fork and join per GEMM collapses when another process holds a core (DEPENDENCIES.md).
  Eigen::setNbThreads(1);
}

namespace {

void check_options(const TrainOptions& o) {
  if (o.steps < 0)
    throw std::invalid_argument("train: steps must be >= 0, got " + std::to_string(o.steps));
  if (o.batch < 1)
    throw std::invalid_argument("train: batch must be >= 1, got " + std::to_string(o.batch));
  if (!(o.lr > 0) || !std::isfinite(o.lr))
    throw std::invalid_argument("train: lr must be positive and finite");
  if (o.ema < 0 || o.ema >= 1) throw std::invalid_argument("train: ema decay must be in [0, 1)");
  if (o.clip < 0) throw std::invalid_argument("train: clip must be >= 0");
  if (!(o.identity_init > 0) || !std::isfinite(o.identity_init))
    throw std::invalid_argument("train: identity_init must be positive and finite");
  if (o.encoder_lr < 0 || !std::isfinite(o.encoder_lr) || o.encoder_shift < 0)
    throw std::invalid_argument("train: encoder_lr and encoder_shift must be >= 0 and finite");
  if (!(o.obs_noise >= 0) || !std::isfinite(o.obs_noise))
    throw std::invalid_argument("train: obs_noise must be >= 0 and finite");
  if (o.checkpoint_every < 1)
    throw std::invalid_argument("train: checkpoint_every must be >= 1, got " +
                                std::to_string(o.checkpoint_every));
  if (o.start_steps < 0 || o.start_repeat < 1)
    throw std::invalid_argument("train: start_steps must be >= 0 and start_repeat >= 1, got " +
                                std::to_string(o.start_steps) + " and " +
                                std::to_string(o.start_repeat));
  if (o.starts_first < 0 || (o.starts_first > 0 && o.start_steps == 0))
    throw std::invalid_argument("train: starts_first must be >= 0, and needs start_steps > 0");
}

// The windows' observations (`given`, or the demos' own) with every token's position moved by
// TrainOptions::obs_noise, drawn from the step alone so that a resumed run draws the same.
const Eigen::MatrixXf& perturbed(const Dataset& data, const std::vector<Window>& picked,
                                 const Eigen::MatrixXf* given, const PolicyConfig& cfg,
                                 const TrainOptions& o, int step, Eigen::MatrixXf& out) {
  const int F = cfg.obs_dim;
  out.resize(static_cast<Eigen::Index>(cfg.obs_tokens) * F,
             static_cast<Eigen::Index>(picked.size()));
  Rng rng(
      base::splitmix64(o.seed ^ (0x4f42534e00000000ull + static_cast<uint64_t>(step))));  // "OBSN"
  for (size_t b = 0; b < picked.size(); ++b) {
    const Window& w = picked[b];
    const Eigen::Index col = static_cast<Eigen::Index>(b);
    out.col(col) =
        given ? given->col(col) : data.demos[static_cast<size_t>(w.demo)].obs.col(w.start);
    for (int t = 0; t < cfg.obs_tokens; ++t)
      for (int axis = 0; axis < 3; ++axis)
        out(t * F + axis, col) += static_cast<float>(o.obs_noise * rng.normal());
  }
  return out;
}

// Names the first parameter tensor whose gradient is NaN or Inf.
std::string first_bad_gradient(const Params<float>& p) {
  for (const ParamEntry& e : p.entries())
    if (!p.grad.segment(static_cast<Eigen::Index>(e.offset), static_cast<Eigen::Index>(e.size()))
             .allFinite())
      return e.name;
  return "?";
}

// The weights, optimizer, EMA and losses of a training checkpoint, with its schedule position;
// the checkpoint must be of this network, schedule, seed and window count. With `encoder`
// training too, its weights and optimizer state as well.
TrainingState resume(Policy& policy, const TrainOptions& o, size_t windows, PoseEncoder* encoder) {
  TrainingCheckpoint c = load_training(o.checkpoint_path);
  const TrainingState& s = c.state;
  auto mismatch = [&](const std::string& what) {
    throw CheckpointError("checkpoint '" + o.checkpoint_path + "': made by other training (" +
                          what + ")");
  };
  if (!(c.policy.config == policy.config)) mismatch("network " + c.policy.config.describe());
  if (s.steps != o.steps)
    mismatch(std::to_string(s.steps) + " steps, not " + std::to_string(o.steps));
  if (s.seed != o.seed)
    mismatch("seed " + std::to_string(s.seed) + ", not " + std::to_string(o.seed));
  if (s.order.size() != windows)
    mismatch(std::to_string(s.order.size()) + " windows, not " + std::to_string(windows));
  policy.norm = c.policy.norm;
  policy.model->params().value = c.policy.model->params().value;
  policy.optimizer = c.policy.optimizer;
  policy.ema = c.policy.ema;
  policy.losses = c.policy.losses;
  if (encoder) {
    if (!c.policy.pose_encoder || !(c.policy.pose_encoder->config() == encoder->config()))
      mismatch("not this pose encoder");
    encoder->params().value = c.policy.pose_encoder->params().value;
    policy.encoder_optimizer = c.policy.encoder_optimizer;
  }
  return c.state;
}

// With o.encoder_lr, a copy of the policy's pose encoder that this training may change.
std::shared_ptr<PoseEncoder> trainable_encoder(Policy& policy, const TrainOptions& o) {
  if (o.encoder_lr <= 0) return nullptr;
  if (!policy.pose_encoder)
    throw std::invalid_argument("train: encoder_lr needs a policy with a pretrained pose encoder");
  auto encoder = std::make_shared<PoseEncoder>(*policy.pose_encoder);
  policy.pose_encoder = encoder;
  return encoder;
}

// One AdamW step of the encoder on the gradient EncoderTraining left, clipped like the policy's.
void encoder_step(PoseEncoder& encoder, AdamWState& state, const TrainOptions& o, int step) {
  Params<float>& p = encoder.params();
  const std::vector<char> all(p.entries().size(), 1);
  const double gn = grad_norm(p, all);
  if (!std::isfinite(gn))
    throw NonFiniteError("training step " + std::to_string(step) +
                         ": non-finite gradient of the pose encoder's " + first_bad_gradient(p));
  const double scale = (o.clip > 0 && gn > o.clip) ? o.clip / gn : 1.0;
  const double lr =
      schedule_lr(step, o.steps, o.warmup, o.encoder_lr, o.min_lr * o.encoder_lr / o.lr);
  adamw_step(p, state, o.adamw, all, lr, scale);
}

void run(Policy& policy, const Dataset& data, const TrainOptions& o, Rng& rng,
         const PoseSupervision* supervision = nullptr) {
  set_threads(o.threads);
  std::shared_ptr<PoseEncoder> encoder = trainable_encoder(policy, o);
  Model<float>& model = *policy.model;
  std::vector<Window> all = windows(data);
  const std::vector<Window> extra =
      extra_start_windows(data, o.start_steps, o.start_repeat, o.start_grasps);
  all.insert(all.end(), extra.begin(), extra.end());
  const std::vector<Window> starts = o.starts_first > 0
                                         ? stage_start_windows(data, o.start_steps, o.start_grasps)
                                         : std::vector<Window>{};
  std::vector<size_t> order(all.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  size_t cursor = order.size();  // forces a shuffle before the first batch
  Rng data_rng = rng.split(), noise_rng = rng.split();
  double loss_sum = 0;
  int loss_n = 0;
  int start = 0;
  if (!o.checkpoint_path.empty() && std::filesystem::exists(o.checkpoint_path)) {
    const TrainingState s = resume(policy, o, all.size(), encoder.get());
    data_rng.set_state(s.data_rng);  // load_training checked both states
    noise_rng.set_state(s.noise_rng);
    order.assign(s.order.begin(), s.order.end());
    cursor = s.cursor;
    loss_sum = s.loss_sum;
    loss_n = static_cast<int>(s.loss_n);
    start = static_cast<int>(s.step);
    if (o.resumed) o.resumed(start);
  }
  const std::vector<char> trainable = trainable_mask(model.params(), o.freeze);
  BatchBuilder builder(policy.config, policy.norm);
  ShardedGradient gradient(model, o.threads);
  std::unique_ptr<EncoderTraining> encoder_training;
  Mat<float> dobs;
  if (encoder)
    encoder_training = std::make_unique<EncoderTraining>(*encoder, policy.config, policy.norm, data,
                                                         o.threads, supervision, o.seed);
  std::vector<Window> picked(static_cast<size_t>(o.batch));
  Eigen::MatrixXf noisy;  // the batch's observations with obs_noise
  for (int step = start; step < o.steps; ++step) {
    // starts_first's steps draw stage-start windows; then epochs of a fresh Fisher-Yates
    // shuffle: every window once per epoch.
    for (int b = 0; b < o.batch; ++b) {
      if (step < o.starts_first && !starts.empty()) {
        picked[static_cast<size_t>(b)] = starts[data_rng.below(starts.size())];
        continue;
      }
      if (cursor == order.size()) {
        for (size_t i = order.size(); i > 1; --i)
          std::swap(order[i - 1], order[data_rng.below_modulo(i)]);
        cursor = 0;
      }
      picked[static_cast<size_t>(b)] = all[order[cursor++]];
    }
    const Eigen::MatrixXf* obs =
        encoder_training ? &encoder_training->estimate(data, picked, o.encoder_shift, step)
                         : nullptr;
    if (o.obs_noise > 0) obs = &perturbed(data, picked, obs, policy.config, o, step, noisy);
    FlowBatch<float>& fb = builder.build(data, picked, noise_rng, o.time, obs);

    const float loss = gradient.compute(fb, encoder_training ? &dobs : nullptr);
    if (!std::isfinite(loss)) {
      // Run the whole batch again with every layer's output checked, to name where it began.
      model.set_check_finite(true);
      try {
        model.loss(fb);
      } catch (const NonFiniteError& e) {
        model.set_check_finite(false);
        throw NonFiniteError("training step " + std::to_string(step) + ": " + e.what());
      }
      model.set_check_finite(false);
      throw NonFiniteError("training step " + std::to_string(step) + ": non-finite loss " +
                           std::to_string(loss));
    }
    const double gn = grad_norm(model.params(), trainable);
    if (!std::isfinite(gn))
      throw NonFiniteError("training step " + std::to_string(step) + ": non-finite gradient of " +
                           first_bad_gradient(model.params()));
    const double scale = (o.clip > 0 && gn > o.clip) ? o.clip / gn : 1.0;
    const double lr = schedule_lr(step, o.steps, o.warmup, o.lr, o.min_lr);
    adamw_step(model.params(), policy.optimizer, o.adamw, trainable, lr, scale);
    if (encoder_training) {
      encoder_training->backward(dobs, step);
      encoder_step(*encoder, policy.encoder_optimizer, o, step);
    }
    if (o.ema > 0) ema_update(policy.ema, model.params().value, o.ema);

    policy.losses.push_back(loss);
    loss_sum += loss;
    ++loss_n;
    if (!o.checkpoint_path.empty() && (step + 1) % o.checkpoint_every == 0 && step + 1 < o.steps)
      save_training(policy,
                    {step + 1, o.steps, o.seed, std::vector<uint64_t>(order.begin(), order.end()),
                     cursor, data_rng.state(), noise_rng.state(), loss_sum, loss_n},
                    o.checkpoint_path);
    if (o.progress && ((step + 1) % std::max(1, o.progress_every) == 0 || step + 1 == o.steps)) {
      o.progress({step + 1, o.steps, loss_sum / loss_n, lr, gn});
      loss_sum = 0;
      loss_n = 0;
    }
  }
}

}  // namespace

Policy train_policy(const Dataset& data, const PolicyConfig& cfg, const TrainOptions& opts,
                    std::shared_ptr<const PoseEncoder> pose_encoder,
                    const PoseSupervision* supervision) {
  check_options(opts);
  validate(data, cfg);
  Policy policy(cfg);
  policy.pose_encoder = std::move(pose_encoder);
  policy.norm = compute_normalization(data, cfg);
  Rng rng(opts.seed);
  Rng init_rng = rng.split();
  policy.model->init(init_rng, opts.identity_init);
  run(policy, data, opts, rng, supervision);
  return policy;
}

void finetune(Policy& policy, const Dataset& data, const TrainOptions& opts) {
  check_options(opts);
  validate(data, policy.config);
  Rng rng(opts.seed);
  rng.split();  // the stream train_policy spends on initial weights, so the streams line up
  run(policy, data, opts, rng);
}

}  // namespace tess::nn
