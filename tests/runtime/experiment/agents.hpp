// Scripted agents for evaluation tests and benchmarks: a sim::Oracle per slot doing the task
// that a function of the slot's instruction and seed picks (the true task, or a wrong one).
#pragma once
#include <functional>
#include <memory>
#include <vector>

#include "tess/experiment/evaluate.hpp"
#include "tess/sim/oracle.hpp"

namespace tess::experiment::test {

using TaskOf = std::function<sim::Task(const std::vector<int>& instruction, std::uint64_t seed)>;

class OracleAgent final : public Agent {
 public:
  OracleAgent(sim::SceneSpec spec, TaskOf task_of)
      : spec_(std::move(spec)), task_of_(std::move(task_of)) {}
  bool needs_images() const override { return false; }
  void reset(int slot, const std::vector<int>& instruction, std::uint64_t seed) override {
    if (slot >= static_cast<int>(oracles_.size()))
      oracles_.resize(static_cast<std::size_t>(slot) + 1);
    oracles_[static_cast<std::size_t>(slot)] =
        std::make_unique<sim::Oracle>(spec_, task_of_(instruction, seed));
  }
  std::vector<sim::Action> act(const std::vector<int>& slots,
                               const std::vector<const sim::Observation*>& obs) override {
    std::vector<sim::Action> out;
    for (std::size_t k = 0; k < slots.size(); ++k)
      out.push_back(oracles_[static_cast<std::size_t>(slots[k])]->act(*obs[k]));
    return out;
  }

 private:
  sim::SceneSpec spec_;
  TaskOf task_of_;
  std::vector<std::unique_ptr<sim::Oracle>> oracles_;
};

// Every combination of the given object, receptacle and button levels (names indexed by the
// instruction levels), as pick_and_place (no buttons) or pick_place_press tuples.
struct Space {
  std::vector<std::string> objects, receptacles, buttons;

  sim::SceneSpec scene() const { return sim::select_scene(objects, receptacles, buttons); }

  sim::Task task(const std::vector<int>& l) const {
    const std::string& o = objects[static_cast<std::size_t>(l[0])];
    const std::string& c = receptacles[static_cast<std::size_t>(l[1])];
    if (buttons.empty()) return {sim::pick(o), sim::place(o, c)};
    return sim::pick_place_press(o, c, buttons[static_cast<std::size_t>(l[2])]);
  }

  std::vector<EvalTuple> tuples() const {
    std::vector<EvalTuple> out;
    const int nb = buttons.empty() ? 1 : static_cast<int>(buttons.size());
    for (int o = 0; o < static_cast<int>(objects.size()); ++o)
      for (int c = 0; c < static_cast<int>(receptacles.size()); ++c)
        for (int b = 0; b < nb; ++b) {
          EvalTuple t;
          t.instruction = buttons.empty() ? std::vector<int>{o, c} : std::vector<int>{o, c, b};
          t.task = task(t.instruction);
          t.levels = {objects[static_cast<std::size_t>(o)],
                      receptacles[static_cast<std::size_t>(c)]};
          if (!buttons.empty()) t.levels.push_back(buttons[static_cast<std::size_t>(b)]);
          out.push_back(t);
        }
    return out;
  }
};

}  // namespace tess::experiment::test
