// Training the pose encoder with the policy, end to end (robomimic trains its image encoders this
// way): each batch's observation tokens are the encoder's estimates from the windows' frames, and
// the flow loss's gradient with respect to those tokens is carried back through the policy's
// normalisation and relative positions into the encoder's weights. The encoder starts from its
// pretrained weights; the frozen route (pose_encoder.hpp) estimates the tokens once instead.
//
// The demos hold a few hundred layouts, which an encoder trained on them alone learns by heart.
// PoseSupervision keeps the pretraining's regression on frames of many layouts beside the flow
// loss, so that the encoder goes on locating the entities in layouts the demos do not show.
#pragma once
#include <cstdint>
#include <memory>
#include <vector>

#include "tess/nn/data.hpp"
#include "tess/nn/normalize.hpp"
#include "tess/nn/pose_encoder.hpp"

namespace tess::nn {

struct PoseSupervision {
  std::vector<CameraFrame> frames;  // each with its state tokens in `targets`
  Eigen::MatrixXf targets;          // (encoder targets, frames), raw units
  float weight = 1.0f;  // of the mean squared error of the normalised targets, beside the flow loss
  int batch = 32;       // frames a step
};

class EncoderTraining {
 public:
  // `enc` is trained in place. Throws std::invalid_argument when a demo has no frames, or
  // frames of another size, or the policy reads keypoints (they have no gradient here), or the
  // supervision's targets do not fit the encoder. `threads` replicas split each batch, as
  // ShardedGradient splits the policy's; `seed` draws the supervision's frames.
  EncoderTraining(PoseEncoder& enc, const PolicyConfig& cfg, const Normalization& norm,
                  const Dataset& data, int threads, const PoseSupervision* supervision = nullptr,
                  uint64_t seed = 0);

  // The encoder's estimates, in raw units, of the observation at each window's start:
  // (obs_tokens * obs_dim, windows), one column per window, as Demo::obs holds them. With
  // `shift` > 0, each camera's frame is first shifted by up to that many pixels either way,
  // edges repeated (robomimic's random crops, DrQ's random shifts), drawn from `step` alone.
  const Eigen::MatrixXf& estimate(const Dataset& data, const std::vector<Window>& picked,
                                  int shift = 0, int step = 0);

  // Sets enc.params().grad to the gradient of the loss whose gradient with respect to the
  // normalised observation tokens of the last estimate() is `dobs` (obs_dim, windows * tokens),
  // plus the supervision's at training step `step`. Returns the supervision's loss (0 without).
  double backward(const Eigen::MatrixXf& dobs, int step = 0);

 private:
  // The normalised estimates (targets, n) of `frames`, split over the replicas.
  void forward(const std::vector<CameraFrame>& frames, Eigen::MatrixXf& out);
  // The gradient of sum(out .* dout) of the last forward, added to enc_'s (set when `first`).
  void add_gradient(const Eigen::MatrixXf& dout, bool first);

  PoseEncoder& enc_;
  PolicyConfig cfg_;
  const Normalization& norm_;
  const PoseSupervision* supervision_;
  uint64_t seed_;
  std::vector<std::unique_ptr<PoseEncoder>> replicas_;  // threads - 1, for shares 1..
  std::vector<std::vector<Mat<float>>> inputs_;         // per share, camera_inputs of its frames
  std::vector<Mat<float>> outputs_;                     // per share, normalised estimates
  Eigen::MatrixXf estimates_, scratch_;
  std::vector<uint8_t> shifted_;  // the shifted frames of the last estimate
  int shares_ = 1, batch_ = 0, windows_ = 0;
};

}  // namespace tess::nn
