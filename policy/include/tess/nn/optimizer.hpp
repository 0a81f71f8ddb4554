// AdamW with decoupled weight decay, a warm-up + cosine learning-rate schedule, global-norm
// gradient clipping and an optional exponential moving average of the weights.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "tess/nn/params.hpp"

namespace tess::nn {

struct AdamWOptions {
  double beta1 = 0.9, beta2 = 0.999, eps = 1e-8;
  double weight_decay = 1e-4;  // applied only to entries with decay = true (matrices)
};

// Moments persist across train and finetune, so they live in the checkpoint.
struct AdamWState {
  Eigen::VectorXf m, v;  // (params) first and second moments
  int64_t step = 0;      // updates taken so far (bias correction)
};

// lr at `step` of `total`: linear from 0 over `warmup` steps, then cosine down to min_lr.
double schedule_lr(int64_t step, int64_t total, int64_t warmup, double lr, double min_lr);

// Which parameter entries are trained: all except those whose name starts with a frozen prefix.
std::vector<char> trainable_mask(const Params<float>& p,
                                 const std::vector<std::string>& frozen_prefixes);

// Global L2 norm of the trainable gradients, in double.
double grad_norm(const Params<float>& p, const std::vector<char>& trainable);

// One AdamW update of the trainable entries with gradient scale `grad_scale` (for clipping).
void adamw_step(Params<float>& p, AdamWState& state, const AdamWOptions& o,
                const std::vector<char>& trainable, double lr, double grad_scale);

// ema = decay * ema + (1 - decay) * value
void ema_update(Eigen::VectorXf& ema, const Eigen::VectorXf& value, double decay);

}  // namespace tess::nn
