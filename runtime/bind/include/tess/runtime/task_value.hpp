// Tasks, stages, rollouts and renders: the simulator reached from scripts; and what the
// experiment builtins need of a task (its stages and instruction for each tuple).
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "tess/design/space.hpp"
#include "tess/experiment/cache.hpp"
#include "tess/lang/interpreter.hpp"
#include "tess/sim/scene.hpp"
#include "tess/sim/stages.hpp"
#include "tess/sim/world.hpp"

namespace tess::runtime {

class StageValue : public lang::NativeObject {
 public:
  explicit StageValue(sim::Stage s) : stage(std::move(s)) {}
  std::string type_name() const override { return "stage"; }
  std::string repr() const override { return sim::describe(stage); }
  bool equals(const NativeObject& other) const override;
  sim::Stage stage;
};

// The levels a policy is told, slot by slot: slot i's vocabulary is every name the task's
// instruction function gives in that slot over all valid tuples, in order of first appearance.
struct InstructionVocab {
  std::vector<std::vector<std::string>> slots;
  std::vector<int> sizes() const;
};

class TaskValue : public lang::NativeObject {
 public:
  std::string type_name() const override { return "task"; }
  std::string repr() const override;
  std::vector<std::string> field_names() const override {
    return {"name", "space", "stages", "instruction"};
  }
  bool get_field(const std::string& field, lang::Value& out) const override;
  void clear_children() override;

  // The stages of a tuple, checked; errors name the builtin `fn`.
  sim::Task stages(lang::Interpreter& in, const design::Tuple& t, const std::string& fn) const;
  // The instruction names of a tuple, and their levels in vocab().
  std::vector<std::string> instruction_names(lang::Interpreter& in, const design::Tuple& t,
                                             const std::string& fn) const;
  const InstructionVocab& vocab(lang::Interpreter& in) const;
  std::vector<int> instruction_levels(lang::Interpreter& in, const design::Tuple& t,
                                      const std::string& fn) const;

  std::string name;
  std::shared_ptr<const design::Space> space;
  lang::Value stages_fn, instruction_fn;  // functions of a tuple record
  sim::SceneSpec scene;

 private:
  mutable std::unique_ptr<InstructionVocab> vocab_;
};

const TaskValue& task_arg(const lang::CallArgs& a, size_t i);

// The script record of an episode's outcome: success, stages [{stage, step}], failure, steps.
lang::Value outcome_value(const sim::Task& task, const sim::Outcome& o);

// The most control steps an episode may run, in rollout, demos and evaluate alike.
inline constexpr int kMaxHorizon = 100000;
// The `horizon:` keyword (default sim::EpisodeOptions's), checked against 1 to kMaxHorizon.
int horizon_arg(const lang::CallArgs& a);

// Where this run's stages run: --out (its cache folder), --jobs (or one worker per core) and
// the interrupt flag Ctrl-C sets.
experiment::StageContext stage_context(const lang::Interpreter& in);

// Runs native code, turning its exceptions into script errors naming the builtin `fn`.
template <class F>
auto guarded(const std::string& fn, F&& f) {
  try {
    return f();
  } catch (const lang::Error&) {
    throw;
  } catch (const lang::ScriptError&) {
    throw;
  } catch (const sim::PhysicsError& e) {
    throw lang::Error(fn + "(): physics failed: " + e.what());
  } catch (const std::exception& e) {
    throw lang::Error(fn + "(): " + e.what());
  }
}

void define_task_builtins(lang::Interpreter& in);

}  // namespace tess::runtime
