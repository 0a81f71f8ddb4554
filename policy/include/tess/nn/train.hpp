// train_policy and finetune: seeded minibatch flow-matching training with AdamW.
#pragma once
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "tess/nn/encoder_training.hpp"
#include "tess/nn/policy.hpp"

namespace tess::nn {

enum class TimeSampling {
  Uniform,
  Beta
};  // t ~ U(0, 1), or t ~ Beta(1.5, 1) (more weight near the data)

struct TrainProgress {
  int step = 0, steps = 0;
  double loss = 0;  // mean of the losses since the last report
  double lr = 0, grad_norm = 0;
};

struct TrainOptions {
  int steps = 1000;
  int batch = 64;
  double lr = 3e-4, min_lr = 0.0;
  int warmup = 100;
  double clip = 1.0;  // global gradient-norm clip; 0 turns it off
  double ema = 0.0;   // EMA decay, e.g. 0.999; 0 turns it off
  AdamWOptions adamw;
  TimeSampling time = TimeSampling::Uniform;
  uint64_t seed = 0;  // data order, flow noise, flow time and (for training) the initial weights
  int threads = 1;
  // Windows starting in the first start_steps steps of each stage (see stage_starts) are drawn
  // start_repeat times per epoch, shared by a demo's stages (see extra_start_windows): every demo
  // begins from the same pose, and each later stage from a similar one, so the instruction alone
  // decides where those chunks go, and they are a small share of all windows.
  int start_steps = 0;
  int start_repeat = 1;
  bool start_grasps = false;  // every grasp starts such windows too (stage_starts' `grasps`)
  // The first starts_first steps draw their batches from those windows alone (at random, with
  // replacement), so that the instruction is read before the rest of the data teaches the policy
  // to follow the motion; the epochs of all windows begin after them. Needs start_steps > 0.
  int starts_first = 0;
  // Initial std of the entity-token and instruction embeddings (train_policy only). At 0.02 the
  // projected token content outweighs a token's identity ~30x and the instruction queries take
  // many thousands of steps to single out their entity; 1.0 starts them comparable.
  double identity_init = 0.02;
  std::vector<std::string> freeze;  // parameter-name prefixes kept fixed, e.g. "obs.", "qformer."
  // Above 0, the policy's pose encoder trains with it, end to end (encoder_training.hpp), at this
  // peak lr on the same schedule, from Demo::frames; 0 keeps it frozen.
  double encoder_lr = 0;
  int encoder_shift = 0;  // with encoder_lr: random shifts of the frames, up to this many pixels
  // Above 0, every observation token's position (its first 3 numbers: state and pose-encoder
  // policies) is moved by normal noise of this many metres per axis, fresh for each window and
  // drawn from the step alone: a policy trained to expect perception error.
  double obs_noise = 0;
  int progress_every = 100;
  std::function<void(const TrainProgress&)>
      progress;  // called every progress_every steps and at the end
  // With a path, a training checkpoint (save_training) is written there every checkpoint_every
  // steps, and training resumes from it when it exists: the result is bit-identical to an
  // uninterrupted run's. The file is left in place at the end for the caller to remove once the
  // result is saved. A checkpoint that cannot be read, or was made for another network, schedule
  // length, seed or number of windows, is a CheckpointError naming it, thrown before any step;
  // the rest (data, lr, batch...) the caller keeps apart by the path (the runtime's cache key).
  std::string checkpoint_path;
  int checkpoint_every = 1000;
  std::function<void(int step)>
      resumed;  // called when training resumes, with the steps already done
};

// A new policy: normalisation from `data`, weights from opts.seed, then opts.steps updates.
// `pose_encoder` is the pretrained encoder whose estimates data's observations are (rgb mode);
// the policy keeps it, or with opts.encoder_lr a copy trained with it, and with `supervision`
// (which must outlive the call) the pretraining's regression beside the flow loss.
Policy train_policy(const Dataset& data, const PolicyConfig& cfg, const TrainOptions& opts,
                    std::shared_ptr<const PoseEncoder> pose_encoder = nullptr,
                    const PoseSupervision* supervision = nullptr);

// Continue training `policy` on `data` with its weights, optimizer moments and normalisation
// (not recomputed, so the network's inputs keep their meaning); a new schedule of opts.steps.
void finetune(Policy& policy, const Dataset& data, const TrainOptions& opts);

// Sets the OpenMP thread count; Eigen's GEMMs are kept single-threaded (parallelism is over the
// batch). train_policy and finetune call it with opts.threads.
void set_threads(int threads);

}  // namespace tess::nn
