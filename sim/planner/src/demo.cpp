// Recorded planned episodes: the state vector, demos retried from derived sub-seeds, single
// episodes with video, and open-loop replay of recorded actions.
#include <functional>
#include <stdexcept>

#include "tess/base/seed.hpp"
#include "tess/planner/planner.hpp"

namespace tess::planner {

namespace {

// Runs one episode recording observations, actions and the state before every action; `label`
// gives the label of the action just taken (the action itself when null).
Recording record(sim::World& world, const sim::Task& task, const sim::Controller& controller,
                 const sim::EpisodeOptions& options, sim::Renderer* renderer,
                 const std::function<sim::Action()>& label = nullptr) {
  Recording rec;
  rec.outcome = sim::run_episode(
      world, task,
      [&](const sim::Observation& obs) {
        rec.states.push_back(world_state(world));
        rec.observations.push_back(obs);
        const sim::Action a = controller(obs);
        sim::check_action(a);
        rec.actions.push_back(a);
        rec.labels.push_back(label ? label() : a);
        return a;
      },
      options, renderer);
  return rec;
}

}  // namespace

std::vector<double> world_state(const sim::World& world) {
  const sim::Pose e = world.eef();
  std::vector<double> s(e.pos.begin(), e.pos.end());
  s.insert(s.end(), e.quat.begin(), e.quat.end());
  const auto g = world.gripper_qpos();
  s.insert(s.end(), g.begin(), g.end());
  const std::vector<double> o = world.object_vector();
  s.insert(s.end(), o.begin(), o.end());
  return s;
}

std::uint64_t attempt_seed(std::uint64_t seed, int attempt) {
  // Attempt a > 0 takes the a-th output of a SplitMix64 generator seeded with `seed`.
  return attempt == 0 ? seed
                      : base::splitmix64(seed + base::kGoldenGamma *
                                                    static_cast<std::uint64_t>(attempt - 1));
}

PlannedDemo plan_demo(const sim::SceneSpec& spec, const sim::Task& task, std::uint64_t seed,
                      const PlannerSettings& settings, const sim::EpisodeOptions& options,
                      sim::Renderer* renderer) {
  if (settings.max_attempts < 1)
    throw std::invalid_argument("plan_demo: max_attempts must be at least 1, got " +
                                std::to_string(settings.max_attempts));
  std::string tried;
  for (int a = 0; a < settings.max_attempts; ++a) {
    PlannedDemo demo;
    demo.seed = attempt_seed(seed, a);
    demo.attempts = a + 1;
    sim::World world(spec, demo.seed);
    Planner planner(spec, task, settings, demo.seed);
    demo.recording = record(
        world, task, [&](const sim::Observation& o) { return planner.act(o); }, options, renderer,
        [&] { return planner.label(); });
    demo.stats = planner.stats();
    if (demo.recording.outcome.success) return demo;
    if (!tried.empty()) tried += ", ";
    tried += std::to_string(demo.seed);
    tried += " (" + sim::describe(demo.recording.outcome, task) + ")";
  }
  std::string name;
  for (const sim::Stage& s : task) {
    if (!name.empty()) name += " ";
    name += sim::describe(s);
  }
  throw std::runtime_error("plan_demo: task " + name + ": all " +
                           std::to_string(settings.max_attempts) +
                           " planned episodes failed, seeds " + tried);
}

sim::Outcome run_planned_episode(const sim::SceneSpec& spec, std::uint64_t seed,
                                 const sim::Task& task, const PlannerSettings& settings,
                                 const sim::EpisodeOptions& options, sim::Renderer* renderer) {
  sim::World world(spec, seed);
  Planner planner(spec, task, settings, seed);
  return sim::run_episode(
      world, task, [&](const sim::Observation& o) { return planner.act(o); }, options, renderer);
}

Recording replay(const sim::SceneSpec& spec, std::uint64_t seed, const sim::Task& task,
                 const std::vector<sim::Action>& actions) {
  if (actions.empty()) throw std::invalid_argument("replay: no actions to replay");
  sim::World world(spec, seed);
  sim::EpisodeOptions options;
  options.horizon = static_cast<int>(actions.size());
  std::size_t t = 0;
  return record(
      world, task, [&](const sim::Observation&) { return actions[t++]; }, options, nullptr);
}

}  // namespace tess::planner
