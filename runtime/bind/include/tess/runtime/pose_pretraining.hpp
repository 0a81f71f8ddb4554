// Pretraining the pose encoder of obs: "rgb" on a dataset's rendered frames, supervised by the
// state tokens the simulator recorded beside them, and caching it (nn/pose_encoder.hpp says why).
#pragma once
#include <memory>
#include <string>

#include "tess/data/dataset.hpp"
#include "tess/lang/interpreter.hpp"
#include "tess/nn/pose_encoder.hpp"

namespace tess::runtime {

// The encoder pretrained for `steps` on `d`'s height x width frames (entities state tokens each)
// and on frames of `layouts` new layouts of its scene, from the cache when it is there. Its seed is fixed, as a downloaded encoder's weights would be: every policy trained
// on `d` shares one encoder, whatever its own seed. Beside the cache file, `.json` records how
// well it locates each entity in held-out demos.
std::shared_ptr<const nn::PoseEncoder> pretrained_pose_encoder(const lang::Interpreter& in, const data::Dataset& d,
                                                               int entities, int height, int width, int steps, int layouts);

}  // namespace tess::runtime
