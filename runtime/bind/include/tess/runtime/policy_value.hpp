// Trained policies as script values, and train_policy / finetune on datasets.
#pragma once
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "tess/experiment/policy_file.hpp"
#include "tess/experiment/pose_pretraining.hpp"
#include "tess/lang/interpreter.hpp"
#include "tess/runtime/stage_jobs.hpp"

namespace tess::runtime {

class TaskValue;

// A trained policy as a script value: the network with its observation mode, the instruction
// vocabulary it was trained with, its cache key and its checkpoint (experiment/policy_file.hpp).
class PolicyValue : public lang::NativeObject, public experiment::TrainedPolicy {
 public:
  explicit PolicyValue(experiment::TrainedPolicy p) : experiment::TrainedPolicy(std::move(p)) {}
  std::string type_name() const override { return "policy"; }
  std::string repr() const override;
  bool get_field(const std::string& name, lang::Value& out) const override;
  std::vector<std::string> field_names() const override;

  // Still being made by a cluster job (--executor slurm): `policy` is untrained, of its shape.
  // Only stage calls see one.
  bool promised = false;
};

const PolicyValue& policy_arg(const lang::CallArgs& a, size_t i, std::string_view name);

// train_policy's settings of the pose encoder's pretraining (encoder_steps, encoder_layouts,
// encoder_grasps, encoder_model), checked; the dataset's and camera's fields are left unset.
// tessera plan keys the pretrainings it plans by them.
experiment::PosePretraining pose_pretraining_settings(const lang::CallArgs& a);

// Whether train_policy with these obs and encoder pretrains a pose encoder on its dataset's
// frames first: every camera policy but the random patch encoder's.
bool pretrains_pose_encoder(std::string_view obs, std::string_view encoder);

// Errors naming the builtin `fn` unless the policy was trained with the instruction levels task
// `t` gives.
void check_vocab(lang::Interpreter& in, const PolicyValue& p, const TaskValue& t,
                 const std::string& fn);

// save(policy, path) / load(path): the checkpoint plus its JSON sidecar "<path>.json".
void save_policy_value(const PolicyValue& p, const std::string& path);
lang::Value load_policy_value(const std::string& path);

void define_policy_builtins(lang::Interpreter& in, const std::shared_ptr<StageCalls>& calls);

}  // namespace tess::runtime
