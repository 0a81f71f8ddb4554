// Shape of the policy network and its inputs; stored in every checkpoint.
#pragma once
#include <string>
#include <vector>

namespace tess::nn {

struct PolicyConfig {
  int obs_tokens = 0;       // To: image patch tokens (all cameras) or entity tokens per step
  int obs_dim = 0;          // F: features of one observation token
  std::vector<int> levels;  // levels of each instruction factor slot (one token per slot)
  int proprio_dim = 9;      // eef pos 3, eef quat 4, gripper qpos 2
  int action_dim = 7;       // OSC_POSE delta position 3, delta axis-angle 3, gripper 1
  int chunk = 16;           // actions denoised together
  int width = 128;          // C
  int heads = 4;
  int qformer_layers = 2;
  int head_layers = 4;
  int mlp_ratio = 4;
  // State mode: every observation token's first 3 features (its position) are taken relative to
  // the eef position (proprio 0..2) before normalisation, so that "where is it from the hand",
  // which the actions depend on, is the same function in every layout (see relative.hpp).
  bool relative_positions = false;

  int slots() const { return static_cast<int>(levels.size()); }
  int total_levels() const;
  // Throws std::invalid_argument naming the first bad field.
  void validate() const;
  bool operator==(const PolicyConfig&) const = default;
  std::string describe() const;
};

}  // namespace tess::nn
