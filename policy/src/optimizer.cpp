// AdamW, schedule, clipping and EMA over the flat parameter buffer.
#include "tess/nn/optimizer.hpp"

#include <cmath>

namespace tess::nn {

double schedule_lr(int64_t step, int64_t total, int64_t warmup, double lr, double min_lr) {
  if (warmup > 0 && step < warmup)
    return lr * static_cast<double>(step + 1) / static_cast<double>(warmup);
  const int64_t span = total - warmup;
  if (span <= 0) return lr;
  const double progress =
      std::min(1.0, static_cast<double>(step - warmup) / static_cast<double>(span));
  return min_lr + 0.5 * (lr - min_lr) * (1.0 + std::cos(3.141592653589793 * progress));
}

std::vector<char> trainable_mask(const Params<float>& p,
                                 const std::vector<std::string>& frozen_prefixes) {
  std::vector<char> mask(p.entries().size(), 1);
  for (size_t i = 0; i < p.entries().size(); ++i)
    for (const std::string& prefix : frozen_prefixes)
      if (p.entries()[i].name.rfind(prefix, 0) == 0) mask[i] = 0;
  return mask;
}

double grad_norm(const Params<float>& p, const std::vector<char>& trainable) {
  double sum = 0;
  for (size_t i = 0; i < p.entries().size(); ++i) {
    if (!trainable[i]) continue;
    const ParamEntry& e = p.entries()[i];
    // Each tensor's sum in float (vectorised), the sum over tensors in double.
    sum += static_cast<double>(
        p.grad.segment(static_cast<Eigen::Index>(e.offset), static_cast<Eigen::Index>(e.size()))
            .squaredNorm());
  }
  return std::sqrt(sum);
}

void adamw_step(Params<float>& p, AdamWState& s, const AdamWOptions& o,
                const std::vector<char>& trainable, double lr, double grad_scale) {
  if (s.m.size() != p.value.size()) {
    s.m.setZero(p.value.size());
    s.v.setZero(p.value.size());
  }
  ++s.step;
  const double bc1 = 1.0 - std::pow(o.beta1, static_cast<double>(s.step));
  const double bc2 = 1.0 - std::pow(o.beta2, static_cast<double>(s.step));
  const float b1 = static_cast<float>(o.beta1), b2 = static_cast<float>(o.beta2),
              gs = static_cast<float>(grad_scale);
  const float step_size = static_cast<float>(lr / bc1),
              rbc2 = static_cast<float>(1.0 / std::sqrt(bc2));
  const float eps = static_cast<float>(o.eps);
  for (size_t i = 0; i < p.entries().size(); ++i) {
    if (!trainable[i]) continue;
    const ParamEntry& e = p.entries()[i];
    const Eigen::Index off = static_cast<Eigen::Index>(e.offset),
                       n = static_cast<Eigen::Index>(e.size());
    auto w = p.value.segment(off, n).array();
    auto m = s.m.segment(off, n).array();
    auto v = s.v.segment(off, n).array();
    const auto g = p.grad.segment(off, n).array() * gs;
    if (e.decay) w *= static_cast<float>(1.0 - lr * o.weight_decay);
    m = b1 * m + (1 - b1) * g;
    v = b2 * v + (1 - b2) * g.square();
    w -= step_size * m / (v.sqrt() * rbc2 + eps);
  }
}

void ema_update(Eigen::VectorXf& ema, const Eigen::VectorXf& value, double decay) {
  if (ema.size() != value.size()) {
    ema = value;
    return;
  }
  ema = static_cast<float>(decay) * ema + static_cast<float>(1.0 - decay) * value;
}

}  // namespace tess::nn
