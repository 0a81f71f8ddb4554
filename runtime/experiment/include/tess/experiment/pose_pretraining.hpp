// Pretraining the pose encoder of obs: "rgb" on a dataset's rendered frames, supervised by the
// state tokens the simulator recorded beside them, and caching it (nn/pose_encoder.hpp says why).
#pragma once
#include <memory>
#include <string>

#include "tess/data/dataset.hpp"
#include "tess/experiment/cache.hpp"
#include "tess/experiment/demos_facts.hpp"
#include "tess/nn/pose_encoder.hpp"

namespace tess::experiment {

struct PretrainedEncoder {
  std::shared_ptr<const nn::PoseEncoder> encoder;
  std::string path;  // its cache file
};

// The encoder pretrained for `steps` on `d`'s height x width frames (its facts' entities state
// tokens each) and on frames of `layouts` new layouts of its scene, from the cache when it is
// there. Its seed is fixed, as a downloaded encoder's weights would be: every policy trained
// on `d` shares one encoder, whatever its own seed. Beside the cache file, `.json` records how
// well it locates each entity in held-out demos.
PretrainedEncoder pretrained_pose_encoder(const StageContext& context, const data::Dataset& d,
                                          const DemosFacts& facts, int height, int width, int steps,
                                          int layouts);

}  // namespace tess::experiment
