// Trained policies as script values, and train_policy / finetune on datasets.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "tess/lang/interpreter.hpp"
#include "tess/nn/policy.hpp"

namespace tess::runtime {

// A policy with what it needs beyond the network: the observation mode, the instruction
// vocabulary it was trained with (to check a task tells it the same levels) and its cache key.
class PolicyValue : public lang::NativeObject {
 public:
  std::string type_name() const override { return "policy"; }
  std::string repr() const override;
  bool get_field(const std::string& name, lang::Value& out) const override;
  std::vector<std::string> field_names() const override;

  std::shared_ptr<const nn::Policy> policy;
  std::string obs;                                // "state" or "rgb"
  std::vector<std::vector<std::string>> vocab;    // instruction levels, slot by slot
  std::string key;                                // cache key of how it was made
};

const PolicyValue& policy_arg(const lang::CallArgs& a, size_t i, std::string_view name);

// save(policy, path) / load(path): the checkpoint plus a JSON sidecar "<path>.json" (obs, vocab, key).
void save_policy_value(const PolicyValue& p, const std::string& path);
lang::Value load_policy_value(const std::string& path);

void define_policy_builtins(lang::Interpreter& in);

}  // namespace tess::runtime
