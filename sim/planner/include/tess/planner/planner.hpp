// The Ipopt demonstration planner: per stage a smooth end-effector trajectory optimisation,
// tracked through the same 20 Hz, 7-number action interface a policy uses.
// CONTRACT between the planner (sim/planner) and the runtime: the helper implementing it may add
// members and functions but must not change what is declared here without telling the lead.
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "tess/sim/episode.hpp"
#include "tess/sim/oracle.hpp"

namespace tess::planner {

struct PlannerSettings {
  int knots = 24;                 // per stage trajectory (over its legs)
  double max_speed = 0.4;         // m/s
  double max_accel = 2.5;         // m/s^2
  double clearance = 0.02;        // m from walls, other objects and the button panel
  double jitter = 0.01;           // m, per-demo waypoint jitter
  double approach_height = 0.10;  // m above the grasp / place / press point (jittered)
  double max_yaw_rate = 1.5;      // rad/s
  int max_attempts = 5;           // plan_demo retries a failed episode with a fresh sub-seed
  bool derivative_test = false;   // run Ipopt's derivative checker on every solve (tests)
  // DART-style perturbation of the executed position action (action units, 1.0 = 5 cm): an
  // AR(1) process per axis with this standard deviation and step-to-step correlation. The
  // tracker corrects it on the next step, so demos visit states off the nominal path together
  // with the action that leads back. 0 leaves the demos unperturbed.
  double noise = 0;
  double noise_corr = 0;
  bool operator==(const PlannerSettings&) const = default;
};
// "knots=24 max_speed=0.4 ..." : every field (numbers exact), for cache keys and dataset
// attributes.
std::string describe(const PlannerSettings& s);

struct SolveStats {
  int stage = 0;
  sim::StageKind kind = sim::StageKind::pick;
  int solves = 1;  // Ipopt runs for the stage (legs lengthened after a failure)
  int status = 0;  // Ipopt's ApplicationReturnStatus
  int iterations = 0;
  double seconds = 0;      // all of the stage's Ipopt runs
  double cpu_seconds = 0;  // the same in this thread's CPU time
};

// A sim::Controller (like sim::Oracle) that plans each stage with Ipopt from the observation
// when the stage begins and tracks the plan. `seed` draws the per-demo randomisation.
class Planner {
 public:
  Planner(const sim::SceneSpec& spec, sim::Task task, const PlannerSettings& settings,
          std::uint64_t seed);
  ~Planner();
  Planner(Planner&&) noexcept;
  // The executed action: the tracker's action plus the perturbation (settings.noise).
  sim::Action act(const sim::Observation& obs);
  // The tracker's own action at the last act(), before the perturbation: the corrective label.
  const sim::Action& label() const;
  const std::vector<SolveStats>& stats() const;
  bool finished() const;  // every stage's plan has been tracked to its end

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// What an episode looked like, step by step: observations[t] and states[t] are before
// actions[t]. state = eef pos 3, eef quat 4, gripper qpos 2, then the object vector.
struct Recording {
  std::vector<sim::Observation> observations;
  std::vector<sim::Action> actions;  // executed: replayed open loop they reproduce the recording
  std::vector<sim::Action> labels;   // the planner's unperturbed actions (= actions without noise)
  std::vector<std::vector<double>> states;
  sim::Outcome outcome;
};
std::vector<double> world_state(const sim::World& world);

struct PlannedDemo {
  std::uint64_t seed = 0;  // the sub-seed that succeeded: world layout and planner jitter
  int attempts = 0;        // episodes run, the successful one included
  Recording recording;
  std::vector<SolveStats> stats;
};

// Plans and records one successful demonstration of `task`, the first attempt from `seed`,
// retries from derived sub-seeds; throws std::runtime_error naming the task and the seeds when
// max_attempts episodes all fail. options.render fills both cameras of every observation.
// The sub-seed of attempt a (0-based) of a demo from `seed`; attempt 0 uses `seed` itself.
std::uint64_t attempt_seed(std::uint64_t seed, int attempt);

PlannedDemo plan_demo(const sim::SceneSpec& spec, const sim::Task& task, std::uint64_t seed,
                      const PlannerSettings& settings, const sim::EpisodeOptions& options,
                      sim::Renderer* renderer);

// One planned episode from (spec, seed), optionally with video: rollout(policy: "planner").
sim::Outcome run_planned_episode(const sim::SceneSpec& spec, std::uint64_t seed,
                                 const sim::Task& task, const PlannerSettings& settings,
                                 const sim::EpisodeOptions& options, sim::Renderer* renderer);

// Replays recorded actions open loop in a fresh world from `seed`: the recording it produces
// (observations without images) must equal the stored one bit for bit.
Recording replay(const sim::SceneSpec& spec, std::uint64_t seed, const sim::Task& task,
                 const std::vector<sim::Action>& actions);

}  // namespace tess::planner
