// The frozen vision encoder: camera images -> patch tokens for the policy's observation input.
// No pretrained weights (DINOv2) can be downloaded here, so tessera makes its own: a two-layer
// convolutional patch encoder (patch x patch stride-patch convolution, ReLU, 1x1 convolution)
// whose weights are drawn from a seed and never trained, plus fixed 2-D sinusoidal position
// embeddings and a seeded embedding per camera. The same seed regenerates the same encoder, so
// a checkpoint or a feature cache only needs to record the EncoderConfig.
#pragma once
#include <cstdint>
#include <vector>

#include "tess/base/eigen.hpp"

namespace tess::nn {

struct EncoderConfig {
  int height = 84, width = 84;  // robomimic's default camera size
  int patch = 14;               // 6 x 6 patches per 84 x 84 camera
  int cameras = 2;              // agentview and eye-in-hand
  int hidden = 128;             // channels of the first convolution
  int features = 64;            // F, channels of each output token
  uint64_t seed = 0;
  void validate() const;  // throws std::invalid_argument naming the bad field
  bool operator==(const EncoderConfig&) const = default;
};

class FrozenEncoder {
 public:
  explicit FrozenEncoder(const EncoderConfig& cfg);

  const EncoderConfig& config() const { return cfg_; }
  int patches_per_camera() const { return (cfg_.height / cfg_.patch) * (cfg_.width / cfg_.patch); }
  int tokens() const { return cfg_.cameras * patches_per_camera(); }  // To for PolicyConfig
  int dim() const { return cfg_.features; }                           // F for PolicyConfig

  // frames[c] points at n consecutive images of camera c, each height x width x 3 uint8 RGB,
  // row-major (robomimic's (N, H, W, 3) layout). Returns (tokens * dim, n): one column per frame,
  // camera-major then row-major patches, the layout Demo::obs expects.
  Eigen::MatrixXf encode(const std::vector<const uint8_t*>& frames, int n) const;

 private:
  EncoderConfig cfg_;
  Eigen::MatrixXf w1_;   // (hidden, patch*patch*3)
  Eigen::VectorXf b1_;   // (hidden)
  Eigen::MatrixXf w2_;   // (features, hidden)
  Eigen::MatrixXf pos_;  // (features, patches_per_camera) fixed 2-D sinusoids
  Eigen::MatrixXf cam_;  // (features, cameras)
};

}  // namespace tess::nn
