// Policy checkpoints with their sidecar, and the checks that keep the two in agreement.
#include "tess/experiment/policy_file.hpp"

#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "tess/design/output.hpp"
#include "tess/nn/checkpoint.hpp"

namespace tess::experiment {

using nlohmann::json;

namespace {

// A sidecar of a checkpoint older than version 4 (which holds no copy of it) is checked against
// what the checkpoint records: an image encoder exactly when obs is "rgb", and in each
// instruction slot as many levels as the network embeds.
void check_sidecar(const TrainedPolicy& p, const std::string& path) {
  const std::string where = "policy '" + path + ".json': ";
  if (p.obs != "state" && p.obs != "rgb")
    throw std::runtime_error(where + "obs is \"" + p.obs + "\", not \"state\" or \"rgb\"");
  const bool rgb = p.policy->encoder.has_value() || p.policy->pose_encoder != nullptr;
  if ((p.obs == "rgb") != rgb)
    throw std::runtime_error(where + "obs \"" + p.obs + "\" does not match the checkpoint '" +
                             path + "', which is " +
                             (rgb ? "an rgb policy (it has an image encoder)"
                                  : "a state policy (it has no image encoder)"));
  const std::vector<int>& levels = p.policy->config.levels;
  if (p.vocab.size() != levels.size())
    throw std::runtime_error(where + "vocab has " + std::to_string(p.vocab.size()) +
                             " instruction slots, the checkpoint '" + path + "' has " +
                             std::to_string(levels.size()));
  for (size_t s = 0; s < levels.size(); ++s)
    if (p.vocab[s].size() != static_cast<size_t>(levels[s]))
      throw std::runtime_error(where + "vocab slot " + std::to_string(s) + " has " +
                               std::to_string(p.vocab[s].size()) + " levels, the checkpoint '" +
                               path + "' has " + std::to_string(levels[s]));
}

}  // namespace

void save_trained_policy(const TrainedPolicy& p, const std::string& path) {
  const std::string sidecar =
      json{{"obs", p.obs}, {"vocab", p.vocab}, {"key", p.key}}.dump(1) + "\n";
  nn::save_policy(*p.policy, path, &sidecar);
  design::write_text_file(path + ".json", sidecar);
}

TrainedPolicy load_trained_policy(const std::string& path) {
  TrainedPolicy p;
  p.policy = std::make_shared<const nn::Policy>(nn::load_policy(path));
  std::ifstream in(path + ".json");
  if (!in)
    throw std::runtime_error("policy '" + path + "': its description '" + path +
                             ".json' is missing");
  try {
    json j = json::parse(in);
    // Checkpoints since version 4 keep the sidecar's text: it must say the same.
    const std::string& kept = p.policy->description;
    if (!kept.empty() && json::parse(kept) != j)
      throw std::runtime_error(
          "policy '" + path + ".json' differs from the description kept inside the checkpoint '" +
          path + "' (was it edited?); the checkpoint's says " + json::parse(kept).dump());
    p.obs = j.at("obs").get<std::string>();
    p.vocab = j.at("vocab").get<Vocabulary>();
    p.key = j.at("key").get<std::string>();
    p.path = path;
  } catch (const json::exception& e) {
    throw std::runtime_error("policy '" + path + ".json': " + e.what());
  }
  check_sidecar(p, path);
  return p;
}

}  // namespace tess::experiment
