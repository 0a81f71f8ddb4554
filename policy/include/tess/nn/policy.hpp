// A trained policy: network configuration and weights, normalisation statistics, optimizer
// state (so finetuning continues where training stopped), EMA weights and the loss curve.
#pragma once
#include <memory>
#include <optional>
#include <vector>

#include "tess/nn/encoder.hpp"
#include "tess/nn/model.hpp"
#include "tess/nn/normalize.hpp"
#include "tess/nn/optimizer.hpp"
#include "tess/nn/pose_encoder.hpp"

namespace tess::nn {

struct Policy {
  explicit Policy(const PolicyConfig& cfg)
      : config(cfg), model(std::make_unique<Model<float>>(cfg)) {}

  PolicyConfig config;
  Normalization norm;
  std::unique_ptr<Model<float>> model;
  AdamWState optimizer;
  Eigen::VectorXf ema;        // (params) EMA of the weights, empty when EMA is off
  std::vector<float> losses;  // training loss of every step, train then finetune appended
  std::optional<EncoderConfig>
      encoder;  // rgb mode: the frozen random encoder the features came from
  std::shared_ptr<const PoseEncoder>
      pose_encoder;              // rgb mode: the pretrained one, whose estimates are the tokens
  AdamWState encoder_optimizer;  // the pose encoder's, when it trained with the policy; else empty
  std::string
      description;  // what its user says of it (tessera: the sidecar's JSON), under the checksum
};

}  // namespace tess::nn
