// A trained policy with what it needs beyond the network, as the train and finetune stages
// write it: the checkpoint plus a JSON sidecar "<path>.json" (obs, vocab, key), whose text the
// checkpoint keeps too, under its checksum, so that an edited sidecar is found.
#pragma once
#include <memory>
#include <string>

#include "tess/experiment/demos_facts.hpp"
#include "tess/nn/policy.hpp"

namespace tess::experiment {

struct TrainedPolicy {
  std::shared_ptr<const nn::Policy> policy;
  std::string obs;   // "state" or "rgb"
  Vocabulary vocab;  // instruction levels, slot by slot (to check a task tells it the same levels)
  std::string key;   // cache key of how it was made
  std::string path;  // the checkpoint it was saved to or loaded from
};

void save_trained_policy(const TrainedPolicy& p, const std::string& path);
// Throws std::runtime_error (or nn::CheckpointError) naming the file when the checkpoint or its
// sidecar is missing, malformed, or the two disagree.
TrainedPolicy load_trained_policy(const std::string& path);

}  // namespace tess::experiment
