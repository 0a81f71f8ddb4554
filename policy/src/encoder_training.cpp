// The pose encoder trained with the policy (see encoder_training.hpp).
#include "tess/nn/encoder_training.hpp"

#include <exception>
#include <stdexcept>
#include <string>

#include "tess/nn/observation.hpp"

namespace tess::nn {

EncoderTraining::EncoderTraining(PoseEncoder& enc, const PolicyConfig& cfg,
                                 const Normalization& norm, const Dataset& data, int threads)
    : enc_(enc), cfg_(cfg), norm_(norm) {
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
  if (threads < 1)
    throw std::invalid_argument("encoder training: threads must be >= 1, got " +
                                std::to_string(threads));
  for (int s = 1; s < threads; ++s) replicas_.push_back(std::make_unique<PoseEncoder>(enc));
  inputs_.resize(static_cast<size_t>(threads));
  outputs_.resize(static_cast<size_t>(threads));
}

const Eigen::MatrixXf& EncoderTraining::estimate(const Dataset& data,
                                                 const std::vector<Window>& picked) {
  const PoseEncoderConfig& e = enc_.config();
  const int B = static_cast<int>(picked.size());
  const size_t frame = static_cast<size_t>(e.height) * e.width * 3;
  batch_ = B;
  shares_ = std::max(1, std::min(static_cast<int>(inputs_.size()), B));
  for (auto& r : replicas_) r->params().value = enc_.params().value;
  std::vector<std::exception_ptr> error(static_cast<size_t>(shares_));
#pragma omp parallel for schedule(static, 1) num_threads(shares_)
  for (int s = 0; s < shares_; ++s) {
    try {
      const int b0 = s * B / shares_, b1 = (s + 1) * B / shares_;
      std::vector<CameraFrame> frames;
      std::vector<size_t> which;
      for (int b = b0; b < b1; ++b) {
        const Window& w = picked[static_cast<size_t>(b)];
        const uint8_t* step = data.demos[static_cast<size_t>(w.demo)].frames.data() +
                              static_cast<size_t>(w.start) * e.cameras * frame;
        CameraFrame f;
        for (int c = 0; c < e.cameras; ++c) f.push_back(step + static_cast<size_t>(c) * frame);
        frames.push_back(f);
        which.push_back(which.size());
      }
      PoseEncoder& enc = s == 0 ? enc_ : *replicas_[static_cast<size_t>(s - 1)];
      inputs_[static_cast<size_t>(s)] = camera_inputs(e, frames, which);
      enc.net().forward(inputs_[static_cast<size_t>(s)], outputs_[static_cast<size_t>(s)]);
    } catch (...) {
      error[static_cast<size_t>(s)] = std::current_exception();
    }
  }
  for (const auto& x : error)
    if (x) std::rethrow_exception(x);
  estimates_.resize(e.targets, B);
  for (int s = 0; s < shares_; ++s)
    estimates_.middleCols(s * B / shares_, outputs_[static_cast<size_t>(s)].cols()) =
        outputs_[static_cast<size_t>(s)];
  enc_.targets.invert(estimates_);
  return estimates_;
}

void EncoderTraining::backward(const Eigen::MatrixXf& dobs) {
  const int F = cfg_.obs_dim, To = cfg_.obs_tokens, B = batch_;
  if (dobs.rows() != F || dobs.cols() != static_cast<Eigen::Index>(B) * To)
    throw std::invalid_argument("encoder training: the observation gradient is " +
                                std::to_string(dobs.rows()) + "x" + std::to_string(dobs.cols()) +
                                ", the last batch needs " + std::to_string(F) + "x" +
                                std::to_string(B * To));
  // c.obs = ((estimate - hand) - mean) / scale per feature, and estimate = out * targets.scale +
  // targets.mean per target: the chain is two per-row scalings. (F, B*To) and (To*F, B) share
  // one column-major layout.
  Eigen::MatrixXf dout = dobs;
  dout.array().colwise() /= norm_.obs.scale.array();
  Eigen::Map<Eigen::MatrixXf> per_item(dout.data(), static_cast<Eigen::Index>(To) * F, B);
  per_item.array().colwise() *= enc_.targets.scale.array();
  std::vector<std::exception_ptr> error(static_cast<size_t>(shares_));
#pragma omp parallel for schedule(static, 1) num_threads(shares_)
  for (int s = 0; s < shares_; ++s) {
    try {
      const int b0 = s * B / shares_, b1 = (s + 1) * B / shares_;
      PoseEncoder& enc = s == 0 ? enc_ : *replicas_[static_cast<size_t>(s - 1)];
      enc.params().grad.setZero();
      enc.net().backward(per_item.middleCols(b0, b1 - b0));
    } catch (...) {
      error[static_cast<size_t>(s)] = std::current_exception();
    }
  }
  for (const auto& x : error)
    if (x) std::rethrow_exception(x);
  for (int s = 1; s < shares_; ++s)  // a fixed order of summation
    enc_.params().grad += replicas_[static_cast<size_t>(s - 1)]->params().grad;
}

}  // namespace tess::nn
