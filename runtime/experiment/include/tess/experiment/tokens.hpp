// The policy's inputs from simulator data: observation tokens (state or rgb) and proprio, as
// arrays over the steps of a demo for training and per step for evaluation, by the same code.
// Every result is column-per-step, the (To*F, T) and (P, T) layouts nn::Demo expects.
//
// State tokens (F = nn::kPoseDim = 7), one per entity in spec order:
//   object i:     [x, y, z, qx, qy, qz, qw]
//   receptacle i: [x, y, z, qx, qy, qz, qw]
//   button i:     [x, y, z, travel (m, <= 0), lit (0 or 1), 0, 0]
// which is sim::Observation::object (see sim/observation.hpp) with each button padded by 2 zeros.
#pragma once
#include <cstdint>

#include "tess/nn/encoder.hpp"
#include "tess/nn/policy.hpp"
#include "tess/sim/observation.hpp"

namespace tess::experiment {

// Buttons in an object vector of object_dim numbers holding `entities` entities; throws
// std::invalid_argument naming both numbers when they do not fit the layout above.
int state_buttons(int object_dim, int entities);

// object: steps x object_dim doubles, row-major (robomimic's obs/object). Returns
// (entities * 7, steps). Throws naming the step and index of a non-finite number.
Eigen::MatrixXf state_tokens(const double* object, int steps, int object_dim, int entities);

// agentview, eye_in_hand: steps images each, H x W x 3 uint8 RGB row-major at the encoder's size.
// Returns (encoder.tokens() * encoder.dim(), steps).
Eigen::MatrixXf rgb_tokens(const nn::FrozenEncoder& encoder, const std::uint8_t* agentview,
                           const std::uint8_t* eye_in_hand, int steps);

// The same through the pretrained pose encoder: its estimate of the state tokens, (entities * 7,
// steps); with `keypoints`, each token followed by the encoder's keypoint of that entity in both
// cameras (nn::observation.hpp), (entities * 11, steps).
Eigen::MatrixXf pose_tokens(const nn::PoseEncoder& encoder, const std::uint8_t* agentview,
                            const std::uint8_t* eye_in_hand, int steps, bool keypoints);

// eef_pos steps x 3, eef_quat steps x 4 (x, y, z, w), gripper_qpos steps x 2, row-major.
// Returns (9, steps): pos, quat, gripper.
Eigen::MatrixXf proprio_tokens(const double* eef_pos, const double* eef_quat,
                               const double* gripper_qpos, int steps);

// One step of the above for a policy: state tokens when it has no encoder; with the pretrained
// pose encoder, its estimate of the state tokens from both cameras; with the random one, its
// patch tokens (the observation must carry images of the encoder's size).
Eigen::VectorXf observation_tokens(const nn::Policy& policy, const sim::Observation& obs);
// The same with an encoder already built (policy_agent builds it once).
Eigen::VectorXf observation_tokens(const nn::Policy& policy, const nn::FrozenEncoder* encoder,
                                   const sim::Observation& obs);
Eigen::VectorXf proprio_tokens(const sim::Observation& obs);

}  // namespace tess::experiment
