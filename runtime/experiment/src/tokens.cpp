// Observation and proprio tokens from simulator arrays; the per-step versions call the array
// versions with one step, so training data and evaluation see identical numbers.
#include "tess/experiment/tokens.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "tess/nn/observation.hpp"

namespace tess::experiment {

namespace {

constexpr int kPose = nn::kPoseDim;
constexpr int kButton = sim::ObjectLayout::kButton;

void check_steps(int steps, const char* what) {
  if (steps < 0)
    throw std::invalid_argument(std::string(what) + ": steps must be >= 0, got " +
                                std::to_string(steps));
}

float finite(double v, const char* what, int step, int index) {
  if (!std::isfinite(v))
    throw std::invalid_argument(std::string(what) + ": non-finite value at step " +
                                std::to_string(step) + ", index " + std::to_string(index));
  return static_cast<float>(v);
}

void check_images(const sim::Observation& obs, int height, int width) {
  for (const sim::Image* img : {&obs.agentview_image, &obs.robot0_eye_in_hand_image})
    if (img->height != height || img->width != width ||
        img->data.size() != static_cast<std::size_t>(height) * width * 3)
      throw std::invalid_argument(
          "observation tokens: the encoder takes " + std::to_string(height) + "x" +
          std::to_string(width) + " images, the observation has " + std::to_string(img->height) +
          "x" + std::to_string(img->width) + (img->empty() ? " (not rendered)" : ""));
}

}  // namespace

int state_buttons(int object_dim, int entities) {
  // 7 numbers per pose entity and 5 per button: object_dim = 7 * entities - 2 * buttons.
  const int missing = kPose * entities - object_dim;
  if (entities < 1 || missing < 0 || missing % (kPose - kButton) != 0 ||
      missing / (kPose - kButton) > entities)
    throw std::invalid_argument("state tokens: an object vector of " + std::to_string(object_dim) +
                                " numbers does not hold " + std::to_string(entities) +
                                " entities (7 per object or receptacle, 5 per button)");
  return missing / (kPose - kButton);
}

Eigen::MatrixXf state_tokens(const double* object, int steps, int object_dim, int entities) {
  check_steps(steps, "state tokens");
  const int buttons = state_buttons(object_dim, entities), poses = entities - buttons;
  Eigen::MatrixXf out = Eigen::MatrixXf::Zero(static_cast<Eigen::Index>(entities) * kPose, steps);
  for (int t = 0; t < steps; ++t) {
    const double* row = object + static_cast<std::ptrdiff_t>(t) * object_dim;
    float* col = out.col(t).data();
    for (int i = 0; i < poses * kPose; ++i) col[i] = finite(row[i], "state tokens", t, i);
    for (int b = 0; b < buttons; ++b)
      for (int k = 0; k < kButton; ++k) {
        const int i = poses * kPose + b * kButton + k;
        col[(poses + b) * kPose + k] = finite(row[i], "state tokens", t, i);
      }
  }
  return out;
}

Eigen::MatrixXf rgb_tokens(const nn::FrozenEncoder& encoder, const std::uint8_t* agentview,
                           const std::uint8_t* eye_in_hand, int steps) {
  check_steps(steps, "rgb tokens");
  if (encoder.config().cameras != 2)
    throw std::invalid_argument("rgb tokens: the encoder takes " +
                                std::to_string(encoder.config().cameras) +
                                " cameras, the simulator gives 2 (agentview, eye_in_hand)");
  return encoder.encode({agentview, eye_in_hand}, steps);
}

Eigen::MatrixXf pose_tokens(const nn::PoseEncoder& encoder, const std::uint8_t* agentview,
                            const std::uint8_t* eye_in_hand, int steps, bool keypoints) {
  check_steps(steps, "pose tokens");
  const nn::PoseEncoderConfig& cfg = encoder.config();
  if (!keypoints) return encoder.encode({agentview, eye_in_hand}, steps);
  if (cfg.cameras != 2 || cfg.targets % kPose != 0)
    throw std::invalid_argument("pose tokens: the encoder takes " + std::to_string(cfg.cameras) +
                                " cameras and estimates " + std::to_string(cfg.targets) +
                                " numbers; keypoint tokens need 2 cameras and 7 numbers an entity");
  Eigen::MatrixXf points;
  const Eigen::MatrixXf poses = encoder.encode({agentview, eye_in_hand}, steps, &points);
  const int entities = cfg.targets / kPose, F = cfg.features, D = kPose + nn::kKeypointDim;
  // Entity e's keypoint is channel e's, which pretraining supervised to peak on it; an entity
  // beyond the channels has none and reads zeros.
  Eigen::MatrixXf out = Eigen::MatrixXf::Zero(static_cast<Eigen::Index>(entities) * D, steps);
  for (int e = 0; e < entities; ++e) {
    out.middleRows(static_cast<Eigen::Index>(e) * D, kPose) = poses.middleRows(e * kPose, kPose);
    for (int c = 0; c < 2 && e < F; ++c)
      for (int axis = 0; axis < 2; ++axis)
        out.row(static_cast<Eigen::Index>(e) * D + kPose + 2 * c + axis) =
            points.row(c * 2 * F + axis * F + e);
  }
  return out;
}

Eigen::MatrixXf proprio_tokens(const double* eef_pos, const double* eef_quat,
                               const double* gripper_qpos, int steps) {
  check_steps(steps, "proprio tokens");
  Eigen::MatrixXf out(9, steps);
  for (int t = 0; t < steps; ++t) {
    for (int k = 0; k < 3; ++k) out(k, t) = finite(eef_pos[3 * t + k], "proprio eef_pos", t, k);
    for (int k = 0; k < 4; ++k)
      out(3 + k, t) = finite(eef_quat[4 * t + k], "proprio eef_quat", t, k);
    for (int k = 0; k < 2; ++k)
      out(7 + k, t) = finite(gripper_qpos[2 * t + k], "proprio gripper_qpos", t, k);
  }
  return out;
}

Eigen::VectorXf observation_tokens(const nn::Policy& policy, const sim::Observation& obs) {
  if (!policy.encoder) return observation_tokens(policy, nullptr, obs);
  const nn::FrozenEncoder encoder(*policy.encoder);
  return observation_tokens(policy, &encoder, obs);
}

Eigen::VectorXf observation_tokens(const nn::Policy& policy, const nn::FrozenEncoder* encoder,
                                   const sim::Observation& obs) {
  const nn::PolicyConfig& cfg = policy.config;
  if (policy.pose_encoder) {
    const nn::PoseEncoderConfig& e = policy.pose_encoder->config();
    check_images(obs, e.height, e.width);
    return pose_tokens(*policy.pose_encoder, obs.agentview_image.data.data(),
                       obs.robot0_eye_in_hand_image.data.data(), 1, nn::reads_keypoints(cfg))
        .col(0);
  }
  if (!encoder) {
    if (cfg.obs_dim != kPose)
      throw std::invalid_argument("observation tokens: a state-mode policy needs obs_dim 7, got " +
                                  std::to_string(cfg.obs_dim) +
                                  " (an rgb policy without its encoder config?)");
    return state_tokens(obs.object.data(), 1, static_cast<int>(obs.object.size()), cfg.obs_tokens)
        .col(0);
  }
  check_images(obs, encoder->config().height, encoder->config().width);
  if (encoder->tokens() != cfg.obs_tokens || encoder->dim() != cfg.obs_dim)
    throw std::invalid_argument(
        "observation tokens: the encoder gives " + std::to_string(encoder->tokens()) +
        " tokens of " + std::to_string(encoder->dim()) + ", the policy takes " +
        std::to_string(cfg.obs_tokens) + " of " + std::to_string(cfg.obs_dim));
  return rgb_tokens(*encoder, obs.agentview_image.data.data(),
                    obs.robot0_eye_in_hand_image.data.data(), 1)
      .col(0);
}

Eigen::VectorXf proprio_tokens(const sim::Observation& obs) {
  return proprio_tokens(obs.robot0_eef_pos.data(), obs.robot0_eef_quat.data(),
                        obs.robot0_gripper_qpos.data(), 1)
      .col(0);
}

}  // namespace tess::experiment
