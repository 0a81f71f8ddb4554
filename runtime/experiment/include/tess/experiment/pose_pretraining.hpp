// Pretraining the pose encoder of obs: "rgb" on a dataset's rendered frames, supervised by the
// state tokens the simulator recorded beside them, and caching it (nn/pose_encoder.hpp says why).
#pragma once
#include <filesystem>
#include <memory>
#include <string>

#include "tess/data/dataset.hpp"
#include "tess/experiment/cache.hpp"
#include "tess/experiment/demos_facts.hpp"
#include "tess/nn/encoder_training.hpp"
#include "tess/nn/pose_encoder.hpp"

namespace tess::experiment {

struct PretrainedEncoder {
  std::shared_ptr<const nn::PoseEncoder> encoder;
  std::string path;  // its cache file
};

// A pretraining as a stage: the dataset it learns from, the frames' size, the entities of its
// state tokens, its steps, how many new layouts of the scene it renders besides the demos, and
// how many grasps of new layouts (frames near the hand and of a held object, where a policy needs
// the estimates most and the wandering hand of the other layouts rarely goes), the network's
// widths (nn::PoseEncoderConfig's by default), and how many times as often as the others the
// frames with an object near the hand are drawn into its batches.
struct PosePretraining {
  std::string data;      // the dataset file
  std::string data_key;  // its cache key
  int height = 0, width = 0, entities = 0, steps = 0, layouts = 0, grasps = 0;
  int channels = nn::PoseEncoderConfig{}.channels, features = nn::PoseEncoderConfig{}.features,
      hidden = nn::PoseEncoderConfig{}.hidden;
  double near_weight = 1;  // of frames with an object within kNearHand of the hand
};

// How near the hand an object must be for its frame to count as one a policy grasps from (m).
constexpr double kNearHand = 0.12;

// The description its cache key is made of.
std::string describe(const PosePretraining& p);

// Pretrains the encoder and writes it to `output`, with `output`.json beside it recording how
// well it locates each entity in held-out demos.
void run_pose_pretraining(const PosePretraining& p, const std::filesystem::path& output);

// The encoder pretrained as `p` says, from the cache when it is there (else made here, on the
// dataset `loaded` when it is open already, or as a cluster job). Its seed is fixed, as a
// downloaded encoder's weights would be: every policy trained on one dataset shares one encoder,
// whatever its own seed.
PretrainedEncoder pretrained_pose_encoder(const StageContext& context, const PosePretraining& p,
                                          const data::Dataset* loaded = nullptr);

// The frames an encoder configured as `cfg` was pretrained on from `d`, its held-out demos left
// out: a sample of the demos' frames, `layouts` new layouts and `grasps` grasps (the same ones,
// drawn from cfg.seed), for an encoder trained with the policy to go on regressing on at `weight`.
struct SupervisionFrames {
  std::vector<std::uint8_t> pixels;  // frame after frame, both cameras each
  nn::PoseSupervision supervision;   // its frames point into `pixels`
};
std::unique_ptr<const SupervisionFrames> supervision_frames(const data::Dataset& d,
                                                            const nn::PoseEncoderConfig& cfg,
                                                            int layouts, int grasps, float weight);

}  // namespace tess::experiment
