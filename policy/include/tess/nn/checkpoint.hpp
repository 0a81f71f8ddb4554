// Versioned policy checkpoints with a checksum, written to a temporary name and renamed.
// Layout: "TESSPOL\0", u32 version, u64 payload bytes, payload, u64 FNV-1a of the payload.
// The payload holds the config, the normalisation, the parameter table (names and shapes) and
// values, the AdamW state, the EMA weights, the loss curve and the encoder (rgb mode): the random
// one's config, or the pretrained one's config, target statistics, weights and (when it trained
// with the policy) AdamW state.
// A training checkpoint ("TESSTRN\0", same framing) holds such a payload for the policy part way
// through training, then where training is in its schedule (TrainingState), so a killed run
// resumes.
#pragma once
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "tess/nn/policy.hpp"

namespace tess::nn {

// Version 2 added PolicyConfig::relative_positions; version 1 files still load (flag off).
// Version 3 added the pretrained pose encoder, version 4 the description, version 5 the pose
// encoder's optimizer state (trained with the policy); older files have none of them.
inline constexpr uint32_t kCheckpointVersion = 5;

// Every rejected checkpoint: what() starts with "checkpoint '<path>': ".
class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// `description` is stored in place of policy.description when given.
void save_policy(const Policy& policy, const std::string& path,
                 const std::string* description = nullptr);
Policy load_policy(const std::string& path);
// As load_policy, and rejects a checkpoint whose network configuration differs from `expected`.
Policy load_policy(const std::string& path, const PolicyConfig& expected);

// Where a training run is in its schedule: with the policy's weights, AdamW state, EMA and losses,
// everything the remaining steps depend on.
// Only the current version is read: an older one is a killed run's leftover of an older build, and
// its training starts again.
inline constexpr uint32_t kTrainingCheckpointVersion = 4;
struct TrainingState {
  int64_t step = 0;                 // steps done
  int64_t steps = 0;                // the schedule's length
  uint64_t seed = 0;                // TrainOptions::seed
  std::vector<uint64_t> order;      // the current epoch's shuffled order of windows
  uint64_t cursor = 0;              // the next position in `order`
  std::string data_rng, noise_rng;  // Rng::state() of the data-order and flow-noise streams
  double loss_sum = 0;              // the progress report's running loss since its last report
  int64_t loss_n = 0;
};

struct TrainingCheckpoint {
  Policy policy;
  TrainingState state;
};

// A pretrained pose encoder on its own ("TESSENC\0", same framing), as the cache keeps it.
void save_pose_encoder(const PoseEncoder& encoder, const std::string& path);
PoseEncoder load_pose_encoder(const std::string& path);

void save_training(const Policy& policy, const TrainingState& state, const std::string& path);
TrainingCheckpoint load_training(const std::string& path);

}  // namespace tess::nn
