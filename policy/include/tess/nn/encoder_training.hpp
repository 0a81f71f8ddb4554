// Training the pose encoder with the policy, end to end (robomimic trains its image encoders this
// way): each batch's observation tokens are the encoder's estimates from the windows' frames, and
// the flow loss's gradient with respect to those tokens is carried back through the policy's
// normalisation and relative positions into the encoder's weights. The encoder starts from its
// pretrained weights; the frozen route (pose_encoder.hpp) estimates the tokens once instead.
#pragma once
#include <memory>
#include <vector>

#include "tess/nn/data.hpp"
#include "tess/nn/normalize.hpp"
#include "tess/nn/pose_encoder.hpp"

namespace tess::nn {

class EncoderTraining {
 public:
  // `enc` is trained in place. Throws std::invalid_argument when a demo has no frames, or
  // frames of another size, or the policy reads keypoints (they have no gradient here).
  // `threads` replicas split each batch, as ShardedGradient splits the policy's.
  EncoderTraining(PoseEncoder& enc, const PolicyConfig& cfg, const Normalization& norm,
                  const Dataset& data, int threads);

  // The encoder's estimates, in raw units, of the observation at each window's start:
  // (obs_tokens * obs_dim, windows), one column per window, as Demo::obs holds them.
  const Eigen::MatrixXf& estimate(const Dataset& data, const std::vector<Window>& picked);

  // Sets enc.params().grad to the gradient of the loss whose gradient with respect to the
  // normalised observation tokens of the last estimate() is `dobs` (obs_dim, windows * tokens).
  void backward(const Eigen::MatrixXf& dobs);

 private:
  PoseEncoder& enc_;
  PolicyConfig cfg_;
  const Normalization& norm_;
  std::vector<std::unique_ptr<PoseEncoder>> replicas_;  // threads - 1, for shares 1..
  std::vector<std::vector<Mat<float>>> inputs_;         // per share, camera_inputs of its frames
  std::vector<Mat<float>> outputs_;                     // per share, normalised estimates
  Eigen::MatrixXf estimates_;
  int shares_ = 1, batch_ = 0;
};

}  // namespace tess::nn
