// The scripted oracle as an evaluation agent: it does the task its instruction names.
#pragma once
#include <map>
#include <memory>
#include <vector>

#include "tess/experiment/evaluate.hpp"
#include "tess/sim/oracle.hpp"

namespace tess::experiment {

class OracleAgent : public Agent {
 public:
  OracleAgent(sim::SceneSpec scene, std::map<std::vector<int>, sim::Task> tasks)
      : scene_(std::move(scene)), tasks_(std::move(tasks)) {}
  bool needs_images() const override { return false; }
  void reset(int slot, const std::vector<int>& instruction, std::uint64_t) override {
    if (static_cast<int>(oracles_.size()) <= slot) oracles_.resize(slot + 1);
    oracles_[slot] = std::make_unique<sim::Oracle>(scene_, tasks_.at(instruction));
  }
  std::vector<sim::Action> act(const std::vector<int>& slots,
                               const std::vector<const sim::Observation*>& obs) override {
    std::vector<sim::Action> out;
    for (size_t k = 0; k < slots.size(); ++k) out.push_back(oracles_[slots[k]]->act(*obs[k]));
    return out;
  }

 private:
  sim::SceneSpec scene_;
  std::map<std::vector<int>, sim::Task> tasks_;
  std::vector<std::unique_ptr<sim::Oracle>> oracles_;
};

}  // namespace tess::experiment
