// One stage's plan from the observation at its start: waypoints from what is known to work with
// this physics (grasp and release heights, pressing depth), jittered per demo, the NLP over its
// legs, the Ipopt solve, and the path sampled at the 20 Hz control rate with the gripper timing.
#pragma once
#include <vector>

#include "tess/planner/geometry.hpp"
#include "tess/planner/planner.hpp"
#include "tess/planner/solve.hpp"
#include "tess/sim/rng.hpp"

namespace tess::planner {

inline constexpr double kControlDt = 0.05;  // s, the 20 Hz control step

// Where the plan wants the eef after a control step.
struct Reference {
  std::array<double, 3> pos{};
  double yaw = 0;
  double grip = -1;        // the gripper command held during the step
  bool until_lit = false;  // a pressing dwell: ends early once the button's lamp is lit
};

// The NLP of a stage before solving: legs (approach + descent, then retreat), the assemblies
// whose clearance they keep, and the gripper commands per leg and dwell.
struct StageProblem {
  sim::StageKind kind = sim::StageKind::pick;
  std::vector<Leg> legs;          // 0: start -> approach -> grasp / release / press, 1: retreat
  std::vector<int> steps;         // control steps per leg
  std::vector<Keepout> keepouts;  // what leg 0's free knots keep clear of (exact volumes)
  Assembly assembly;              // what hangs below the eef on leg 0
  int dropped_obstacles = 0;      // keep-outs left out because the start was already inside
  double grip_before = -1, grip_after = 1;  // on leg 0, and from the dwell on
  int dwell = 6;                            // control steps between the legs
  bool dwell_until_lit = false;
  int button = -1;  // press: the button whose lamp ends the dwell
  Limits limits;
};

// Throws std::invalid_argument naming the stage when a name is not in the scene.
StageProblem stage_problem(const sim::SceneSpec& spec, const sim::Stage& stage,
                           const sim::Observation& obs, const PlannerSettings& settings,
                           sim::Rng& rng);

struct StagePlan {
  StageProblem problem;
  SolveResult result;                               // the last solve
  int solves = 0;                                   // longer durations are tried when a solve fails
  double total_seconds = 0, total_cpu_seconds = 0;  // over all solves
  std::vector<std::vector<Knot>> knots;             // per leg, the solution
  std::vector<Reference> steps;                     // one per control step
};

// Solves the stage, lengthening its legs when Ipopt does not succeed, and samples the result.
StagePlan plan_stage(const sim::SceneSpec& spec, const sim::Stage& stage,
                     const sim::Observation& obs, const PlannerSettings& settings, sim::Rng& rng);

// The leg's position and yaw at time t (s) from its knots (cubic Hermite, resting ends).
Knot sample(const std::vector<Knot>& knots, double dt, double t);

}  // namespace tess::planner
