// Versioned policy checkpoints with a checksum, written to a temporary name and renamed.
// Layout: "TESSPOL\0", u32 version, u64 payload bytes, payload, u64 FNV-1a of the payload.
// The payload holds the config, the normalisation, the parameter table (names and shapes) and
// values, the AdamW state, the EMA weights, the loss curve and the encoder config (rgb mode).
#pragma once
#include <stdexcept>
#include <string>

#include "tess/nn/policy.hpp"

namespace tess::nn {

// Version 2 added PolicyConfig::relative_positions; version 1 files still load (flag off).
inline constexpr uint32_t kCheckpointVersion = 2;

// Every rejected checkpoint: what() starts with "checkpoint '<path>': ".
class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

void save_policy(const Policy& policy, const std::string& path);
Policy load_policy(const std::string& path);
// As load_policy, and rejects a checkpoint whose network configuration differs from `expected`.
Policy load_policy(const std::string& path, const PolicyConfig& expected);

}  // namespace tess::nn
