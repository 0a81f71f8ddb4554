// The pose encoder trained with the policy (see encoder_training.hpp).
#include "tess/nn/encoder_training.hpp"

#include <algorithm>
#include <exception>
#include <optional>
#include <stdexcept>
#include <string>

#include "tess/nn/observation.hpp"
#include "tess/nn/rng.hpp"

namespace tess::nn {

namespace {

// Runs body(s) for s in [0, n) on n threads, rethrowing the first exception.
template <class Body>
void on_shares(int n, const Body& body) {
  std::vector<std::exception_ptr> error(static_cast<size_t>(n));
#pragma omp parallel for schedule(static, 1) num_threads(n)
  for (int s = 0; s < n; ++s) {
    try {
      body(s);
    } catch (...) {
      error[static_cast<size_t>(s)] = std::current_exception();
    }
  }
  for (const auto& x : error)
    if (x) std::rethrow_exception(x);
}

// `image` (h x w x 3) moved by (dx, dy) pixels into `out`, the edge pixels repeated.
void shift_frame(const uint8_t* image, int h, int w, int dx, int dy, uint8_t* out) {
  for (int y = 0; y < h; ++y) {
    const int sy = std::clamp(y - dy, 0, h - 1);
    for (int x = 0; x < w; ++x) {
      const int sx = std::clamp(x - dx, 0, w - 1);
      std::copy_n(image + (static_cast<size_t>(sy) * w + sx) * 3, 3,
                  out + (static_cast<size_t>(y) * w + x) * 3);
    }
  }
}

}  // namespace

EncoderTraining::EncoderTraining(PoseEncoder& enc, const PolicyConfig& cfg,
                                 const Normalization& norm, const Dataset& data, int threads,
                                 const PoseSupervision* supervision, uint64_t seed)
    : enc_(enc), cfg_(cfg), norm_(norm), supervision_(supervision), seed_(seed) {
  const PoseEncoderConfig& e = enc.config();
  if (reads_keypoints(cfg) || cfg.obs_dim != kPoseDim || e.targets != cfg.obs_tokens * cfg.obs_dim)
    throw std::invalid_argument(
        "encoder training: the encoder estimates " + std::to_string(e.targets) +
        " numbers, the policy reads " + std::to_string(cfg.obs_tokens) + " tokens of " +
        std::to_string(cfg.obs_dim) +
        (reads_keypoints(cfg) ? " (keypoints, which are not trained)" : ""));
  if (norm.obs.dim() != cfg.obs_dim)
    throw std::invalid_argument("encoder training: the observation normalisation has " +
                                std::to_string(norm.obs.dim()) + " dims, the policy reads " +
                                std::to_string(cfg.obs_dim));
  const size_t per_step = static_cast<size_t>(e.cameras) * e.height * e.width * 3;
  for (size_t i = 0; i < data.demos.size(); ++i) {
    const Demo& d = data.demos[i];
    if (d.frames.size() != per_step * static_cast<size_t>(d.steps()))
      throw std::invalid_argument("encoder training: demo " + std::to_string(i) + " has " +
                                  std::to_string(d.frames.size()) + " bytes of frames, its " +
                                  std::to_string(d.steps()) + " steps need " +
                                  std::to_string(per_step * static_cast<size_t>(d.steps())) +
                                  (d.frames.empty() ? " (loaded without images?)" : ""));
  }
  if (supervision &&
      (supervision->targets.rows() != e.targets ||
       supervision->targets.cols() != static_cast<Eigen::Index>(supervision->frames.size()) ||
       supervision->frames.empty() || supervision->batch < 1 || !(supervision->weight >= 0)))
    throw std::invalid_argument(
        "encoder training: the pose supervision has " + std::to_string(supervision->frames.size()) +
        " frames and targets of " + std::to_string(supervision->targets.rows()) + "x" +
        std::to_string(supervision->targets.cols()) + " (the encoder estimates " +
        std::to_string(e.targets) + "), batch " + std::to_string(supervision->batch) + ", weight " +
        std::to_string(supervision->weight));
  if (threads < 1)
    throw std::invalid_argument("encoder training: threads must be >= 1, got " +
                                std::to_string(threads));
  for (int s = 1; s < threads; ++s) replicas_.push_back(std::make_unique<PoseEncoder>(enc));
  inputs_.resize(static_cast<size_t>(threads));
  outputs_.resize(static_cast<size_t>(threads));
}

void EncoderTraining::forward(const std::vector<CameraFrame>& frames, Eigen::MatrixXf& out) {
  const int n = static_cast<int>(frames.size());
  batch_ = n;
  shares_ = std::max(1, std::min(static_cast<int>(inputs_.size()), n));
  for (auto& r : replicas_) r->params().value = enc_.params().value;
  on_shares(shares_, [&](int s) {
    std::vector<size_t> which;
    for (int i = s * n / shares_; i < (s + 1) * n / shares_; ++i)
      which.push_back(static_cast<size_t>(i));
    PoseEncoder& enc = s == 0 ? enc_ : *replicas_[static_cast<size_t>(s - 1)];
    inputs_[static_cast<size_t>(s)] = camera_inputs(enc_.config(), frames, which);
    enc.net().forward(inputs_[static_cast<size_t>(s)], outputs_[static_cast<size_t>(s)]);
  });
  out.resize(enc_.config().targets, n);
  for (int s = 0; s < shares_; ++s)
    out.middleCols(s * n / shares_, outputs_[static_cast<size_t>(s)].cols()) =
        outputs_[static_cast<size_t>(s)];
}

void EncoderTraining::add_gradient(const Eigen::MatrixXf& dout, bool first) {
  const int n = batch_;
  on_shares(shares_, [&](int s) {
    PoseEncoder& enc = s == 0 ? enc_ : *replicas_[static_cast<size_t>(s - 1)];
    if (s > 0 || first) enc.params().grad.setZero();
    enc.net().backward(dout.middleCols(s * n / shares_, (s + 1) * n / shares_ - s * n / shares_));
  });
  for (int s = 1; s < shares_; ++s)  // a fixed order of summation
    enc_.params().grad += replicas_[static_cast<size_t>(s - 1)]->params().grad;
}

const Eigen::MatrixXf& EncoderTraining::estimate(const Dataset& data,
                                                 const std::vector<Window>& picked, int shift,
                                                 int step) {
  const PoseEncoderConfig& e = enc_.config();
  const size_t frame = static_cast<size_t>(e.height) * e.width * 3;
  if (shift < 0) throw std::invalid_argument("encoder training: negative shift");
  std::optional<Rng> rng;  // the step's shifts, when there are any
  if (shift > 0) {
    shifted_.resize(picked.size() * static_cast<size_t>(e.cameras) * frame);
    rng.emplace(seed_ ^ (0x5348494600000000ull + static_cast<uint64_t>(step)));  // "SHIF"
  }
  std::vector<CameraFrame> frames;
  for (size_t b = 0; b < picked.size(); ++b) {
    const Window& w = picked[b];
    const uint8_t* at = data.demos[static_cast<size_t>(w.demo)].frames.data() +
                        static_cast<size_t>(w.start) * e.cameras * frame;
    CameraFrame f;
    for (int c = 0; c < e.cameras; ++c) {
      const uint8_t* image = at + static_cast<size_t>(c) * frame;
      if (shift > 0) {
        uint8_t* out = shifted_.data() + (b * static_cast<size_t>(e.cameras) + c) * frame;
        const int dx = static_cast<int>(rng->below_modulo(2 * shift + 1)) - shift;
        const int dy = static_cast<int>(rng->below_modulo(2 * shift + 1)) - shift;
        shift_frame(image, e.height, e.width, dx, dy, out);
        image = out;
      }
      f.push_back(image);
    }
    frames.push_back(std::move(f));
  }
  forward(frames, estimates_);
  windows_ = static_cast<int>(picked.size());
  enc_.targets.invert(estimates_);
  return estimates_;
}

double EncoderTraining::backward(const Eigen::MatrixXf& dobs, int step) {
  const int F = cfg_.obs_dim, To = cfg_.obs_tokens, B = windows_;
  if (dobs.rows() != F || dobs.cols() != static_cast<Eigen::Index>(B) * To || batch_ != B)
    throw std::invalid_argument("encoder training: the observation gradient is " +
                                std::to_string(dobs.rows()) + "x" + std::to_string(dobs.cols()) +
                                ", the last estimate needs " + std::to_string(F) + "x" +
                                std::to_string(B * To));
  // c.obs = ((estimate - hand) - mean) / scale per feature, and estimate = out * targets.scale +
  // targets.mean per target: the chain is two per-row scalings. (F, B*To) and (To*F, B) share
  // one column-major layout.
  Eigen::MatrixXf dout = dobs;
  dout.array().colwise() /= norm_.obs.scale.array();
  Eigen::Map<Eigen::MatrixXf> per_item(dout.data(), static_cast<Eigen::Index>(To) * F, B);
  scratch_ = per_item.array().colwise() * enc_.targets.scale.array();
  add_gradient(scratch_, true);
  if (!supervision_ || supervision_->weight == 0) return 0;

  // The pretraining's regression on a batch of the supervision's frames, drawn from the step
  // alone so that a resumed run draws the same ones.
  const PoseSupervision& sup = *supervision_;
  Rng rng(seed_ ^ (0x5355500000000000ull + static_cast<uint64_t>(step)));
  std::vector<CameraFrame> frames;
  Eigen::MatrixXf want(sup.targets.rows(), sup.batch);
  for (int j = 0; j < sup.batch; ++j) {
    const size_t i = rng.below_modulo(sup.frames.size());
    frames.push_back(sup.frames[i]);
    want.col(j) = sup.targets.col(static_cast<Eigen::Index>(i));
  }
  enc_.targets.apply(want);
  forward(frames, scratch_);
  scratch_ -= want;
  const double loss = scratch_.squaredNorm() / static_cast<double>(scratch_.size());
  scratch_ *= 2.0f * sup.weight / static_cast<float>(scratch_.size());
  add_gradient(scratch_, false);
  return sup.weight * loss;
}

}  // namespace tess::nn
