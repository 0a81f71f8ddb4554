// The two observation modes and the configurations they imply.
//  rgb:   FrozenEncoder patch tokens of both cameras, one token per patch (To = cameras x patches,
//         F = encoder features); encode a dataset's frames once and store them in Demo::obs.
//  state: one token per entity (object, receptacle, button) holding its pose: position 3 and
//         quaternion 4 (F = 7), entities in a fixed order so the learned token embedding knows
//         which is which. A step's (7, entities) pose matrix is Demo::obs's column as it is.
//  rgb through the pretrained pose encoder: the state tokens as the encoder estimates them, and
//         with encoder "pose_keypoints" each token followed by the encoder's keypoint of that
//         entity in both cameras (x, y in [-1, 1], agentview then eye-in-hand; F = 11).
#pragma once
#include <vector>

#include "tess/nn/config.hpp"
#include "tess/nn/encoder.hpp"

namespace tess::nn {

inline constexpr int kPoseDim = 7;
inline constexpr int kKeypointDim = 4;  // an entity's keypoint (x, y) in each of the two cameras

// The network configuration for each mode; the width, depths and chunk keep their defaults.
PolicyConfig rgb_config(const FrozenEncoder& encoder, const std::vector<int>& levels);
PolicyConfig state_config(int entities, const std::vector<int>& levels);
// A pose-encoder policy: state-shaped, with each token's keypoints appended when `keypoints`.
PolicyConfig pose_config(int entities, const std::vector<int>& levels, bool keypoints);
// Whether a pose-encoder policy of configuration `c` reads the keypoints (F = 11, not 7).
inline bool reads_keypoints(const PolicyConfig& c) { return c.obs_dim == kPoseDim + kKeypointDim; }

}  // namespace tess::nn
