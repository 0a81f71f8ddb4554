// Shared planner test helpers: real observations at the start of each stage kind, the paper's
// levels, and bit-exact comparisons of recordings.
#pragma once
#include <cstring>
#include <string>
#include <vector>

#include "tess/planner/planner.hpp"
#include "tess/planner/stage_plan.hpp"

namespace tess::planner::test {

inline const std::vector<std::string> kObjects = {"cross", "cube", "cylinder", "milk"};
inline const std::vector<std::string> kReceptacles = {"bin", "mug", "plate", "mug_nh"};
inline const std::vector<std::string> kButtons = {"red", "green", "blue", "yellow"};

// A world from `seed` after the planner has done `before` (nothing: the start), and the stage
// that comes next: pick(cube) at the start, place(cube, mug) with the cube held, press(red)
// with the cube in the mug.
struct StageCase {
  sim::Stage stage;
  sim::Observation obs;
};

inline StageCase stage_case(sim::StageKind kind, std::uint64_t seed) {
  const sim::SceneSpec spec = sim::default_scene();
  const sim::Task all = sim::pick_place_press("cube", "mug", "red");
  const int k = static_cast<int>(kind);
  sim::World world(spec, seed);
  if (k > 0) {
    const sim::Task before(all.begin(), all.begin() + k);
    // Through the end of the earlier stages' plans (retreats included), as in a full task.
    Planner planner(spec, before, PlannerSettings{}, seed);
    for (int step = 0; step < 500; ++step) {
      const sim::Action a = planner.act(sim::observe(world, nullptr));
      if (planner.finished()) break;
      world.step(a);
    }
  }
  return {all[k], sim::observe(world, nullptr)};
}

inline bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

inline bool same_actions(const std::vector<sim::Action>& a, const std::vector<sim::Action>& b) {
  return a.size() == b.size() &&
         std::memcmp(a.data(), b.data(), a.size() * sizeof(sim::Action)) == 0;
}

inline const char* kind_name(sim::StageKind k) {
  return k == sim::StageKind::pick ? "pick" : k == sim::StageKind::place ? "place" : "press";
}

}  // namespace tess::planner::test
