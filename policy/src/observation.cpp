// Configurations of the rgb and state observation modes.
#include "tess/nn/observation.hpp"

#include <stdexcept>
#include <string>

namespace tess::nn {

PolicyConfig rgb_config(const FrozenEncoder& encoder, const std::vector<int>& levels) {
  PolicyConfig c;
  c.obs_tokens = encoder.tokens();
  c.obs_dim = encoder.dim();
  c.levels = levels;
  c.validate();
  return c;
}

PolicyConfig state_config(int entities, const std::vector<int>& levels) {
  if (entities <= 0)
    throw std::invalid_argument("state observation: need at least one entity, got " +
                                std::to_string(entities));
  PolicyConfig c;
  c.obs_tokens = entities;
  c.obs_dim = kPoseDim;
  c.levels = levels;
  c.validate();
  return c;
}

PolicyConfig pose_config(int entities, const std::vector<int>& levels, bool keypoints) {
  PolicyConfig c = state_config(entities, levels);
  if (keypoints) c.obs_dim = kPoseDim + kKeypointDim;
  return c;
}

}  // namespace tess::nn
