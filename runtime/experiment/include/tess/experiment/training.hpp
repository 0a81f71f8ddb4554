// The train and finetune stages: a flow-matching policy trained from scratch on a dataset, or a
// trained one continued on new data. A dataset's demos become the network's tokens (frame
// features computed once per dataset by the frozen encoder); training shows a progress line and
// writes a training checkpoint beside its output, so that a run killed part way resumes.
#pragma once
#include <filesystem>
#include <map>
#include <memory>
#include <string>

#include "tess/data/dataset.hpp"
#include "tess/experiment/cache.hpp"
#include "tess/experiment/demos_facts.hpp"
#include "tess/experiment/policy_file.hpp"
#include "tess/nn/pose_encoder.hpp"
#include "tess/nn/train.hpp"

namespace tess::experiment {

struct Training {
  bool finetune = false;
  std::string
      description;   // the JSON text its key is made of (the arguments as the script gave them)
  std::string data;  // the dataset file
  std::string obs = "state";  // train: "state" or "rgb"
  std::string
      pose_encoder;  // train, rgb: the pretrained pose encoder's file; empty: the random encoder
  // train, options.encoder_lr > 0: the pretraining's regression kept beside the flow loss at
  // this weight (0: none), on the pretraining's frames with its `supervision_layouts` layouts.
  double supervision_weight = 0;
  int supervision_layouts = 0, supervision_grasps = 0;
  // train, rgb with a frozen pose encoder: the policy learns from the recorded poses, as a state
  // policy does, and reads the encoder's estimates only when it acts.
  bool true_poses = false;
  nn::PolicyConfig config;   // train: the network
  nn::TrainOptions options;  // the schedule; progress, checkpoint and resume are set when it runs
  std::string base;          // finetune: the policy file it continues
  // What the process that built the stage has in memory already; a spec file holds the paths.
  std::shared_ptr<const data::Dataset> loaded_data;
  std::shared_ptr<const nn::PoseEncoder> loaded_encoder;
  std::shared_ptr<const TrainedPolicy> loaded_base;
};

// A training stage's kind as <out>/stages.csv and `tessera plan` rate it: "finetune", "train" (a
// state policy), "train_rgb" (a camera policy through a frozen encoder, whose features are
// computed once) or "train_e2e" (the encoder trained with the policy: every step runs it on the
// frames), since their steps differ in cost by orders of magnitude.
const char* timed_kind(bool finetune, const std::string& obs, double encoder_lr);

// A dataset's demos in the network's layout, with the facts demos recorded about them.
struct TrainingData {
  nn::Dataset data;
  DemosFacts facts;
};

// Datasets converted by one session, keyed by dataset key, observation mode and pose encoder:
// the frozen encoder's features of a dataset are computed once.
class TrainingDataCache {
 public:
  // `keypoints`: a pose-encoder policy's tokens carry the encoder's keypoints (ignored without
  // `pose`). `frames`: the demos keep their camera images, for an encoder trained with the
  // policy (ignored without `pose`). `threads` encode the frames.
  std::shared_ptr<const TrainingData> get(const data::Dataset& d, const std::string& obs,
                                          const nn::PoseEncoder* pose, bool keypoints,
                                          bool frames = false, int threads = 1);
  // `d` as trained policy `p` reads it (its observation mode, pose encoder and keypoints);
  // throws std::runtime_error when d's instruction levels are not the policy's.
  std::shared_ptr<const TrainingData> get(const data::Dataset& d, const TrainedPolicy& p,
                                          bool frames = false, int threads = 1);

 private:
  std::map<std::string, std::shared_ptr<const TrainingData>> converted_;
};

// 16 hex digits of a hash of an encoder's weights: it names the encoder in a policy's key.
std::string weights_key(const nn::PoseEncoder& e);

// The random frozen encoder of a dataset's camera size.
nn::EncoderConfig encoder_for(const DemosFacts& f);

// Trains (or finetunes) and writes the policy to `output` (checkpoint and sidecar), its key `key`.
// Training checkpoints go to "<output>.partial" and training resumes from one; an unreadable one
// is reported, removed, and training starts again from step 0. `converted` may be null.
TrainedPolicy run_training(const Training& t, const std::string& key,
                           const std::filesystem::path& output, TrainingDataCache* converted);

// The policy of `t`: from the cache, or trained (another run training it is waited for).
TrainedPolicy trained_policy(const StageContext& context, Training t, TrainingDataCache* converted);

}  // namespace tess::experiment
