// evaluate: episodes planned into work items (lockstep groups, or one recorded episode), run in
// forked workers, their outcomes sent back as bytes and summarised in the parent.
#include "tess/experiment/evaluate.hpp"

#include <algorithm>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <utility>

#include "tess/base/seed.hpp"
#include "tess/experiment/progress.hpp"
#include "tess/experiment/workers.hpp"
#include "wire.hpp"

namespace tess::experiment {

namespace {

std::string episode_name(const EvalSpec& spec, const Episode& e) {
  return "tuple " + std::to_string(e.tuple) + " (" +
         tuple_name(spec.tuples[static_cast<std::size_t>(e.tuple)]) + ") trial " +
         std::to_string(e.trial);
}

void validate(const EvalSpec& spec) {
  if (spec.trials < 1)
    throw std::invalid_argument("evaluate: trials must be >= 1, got " +
                                std::to_string(spec.trials));
  if (spec.horizon < 1)
    throw std::invalid_argument("evaluate: horizon must be >= 1, got " +
                                std::to_string(spec.horizon));
  if (spec.batch < 1)
    throw std::invalid_argument("evaluate: batch must be >= 1, got " + std::to_string(spec.batch));
  if (spec.videos < 0)
    throw std::invalid_argument("evaluate: videos must be >= 0, got " +
                                std::to_string(spec.videos));
  if (spec.videos > 0 && spec.video_dir.empty())
    throw std::invalid_argument("evaluate: videos need a video_dir");
  sim::validate(spec.scene);
  for (std::size_t i = 0; i < spec.tuples.size(); ++i) {
    try {
      sim::StageTracker check(spec.scene, spec.tuples[i].task);
    } catch (const std::exception& e) {
      throw std::invalid_argument("evaluate: tuple " + std::to_string(i) + " (" +
                                  tuple_name(spec.tuples[i]) + "): " + e.what());
    }
  }
}

// A unit of work for one worker: episodes run in lockstep, or one episode that records a video.
struct Item {
  std::vector<int> episodes;  // indices into the tuple-major episode list
  bool video = false;
};

std::vector<Item> plan_items(const EvalSpec& spec, const std::vector<Episode>& episodes) {
  std::vector<Item> items;
  Item group;
  for (int i = 0; i < static_cast<int>(episodes.size()); ++i) {
    if (!episodes[static_cast<std::size_t>(i)].video.empty()) {
      items.push_back({{i}, true});
      continue;
    }
    group.episodes.push_back(i);
    if (static_cast<int>(group.episodes.size()) == spec.batch)
      items.push_back(std::exchange(group, {}));
  }
  if (!group.episodes.empty()) items.push_back(group);
  return items;
}

// Steps every unfinished episode once per round, with one agent call for all of them, until
// each succeeded or reached the horizon; the same loop as sim::run_episode, interleaved.
std::vector<sim::Outcome> run_lockstep(const EvalSpec& spec, const std::vector<Episode>& eps,
                                       Agent& agent, sim::Renderer* renderer) {
  const std::size_t n = eps.size();
  std::vector<sim::World> worlds;
  std::vector<sim::StageTracker> trackers;
  worlds.reserve(n);
  trackers.reserve(n);
  for (std::size_t k = 0; k < n; ++k) {
    const EvalTuple& t = spec.tuples[static_cast<std::size_t>(eps[k].tuple)];
    worlds.emplace_back(spec.scene, eps[k].seed);
    trackers.emplace_back(spec.scene, t.task);
    try {
      agent.reset(static_cast<int>(k), t.instruction, eps[k].seed);
    } catch (const std::exception& e) {
      throw std::runtime_error("the agent's reset for " + episode_name(spec, eps[k]) + ": " +
                               e.what());
    }
  }
  std::vector<sim::Outcome> out(n);
  std::vector<int> active(n);
  for (std::size_t k = 0; k < n; ++k) active[k] = static_cast<int>(k);
  std::vector<sim::Observation> obs;
  std::vector<const sim::Observation*> ptrs;
  sim::Renderer* camera = agent.needs_images() ? renderer : nullptr;
  for (int steps = 1; !active.empty(); ++steps) {
    obs.clear();
    ptrs.clear();
    for (int k : active) obs.push_back(sim::observe(worlds[static_cast<std::size_t>(k)], camera));
    for (const sim::Observation& o : obs) ptrs.push_back(&o);
    std::vector<sim::Action> actions;
    try {
      actions = agent.act(active, ptrs);
    } catch (const std::exception& e) {
      throw std::runtime_error(
          "the agent at step " + std::to_string(steps) + " of " +
          episode_name(spec, eps[static_cast<std::size_t>(active.front())]) +
          (active.size() > 1 ? " and " + std::to_string(active.size() - 1) + " more" : "") + ": " +
          e.what());
    }
    if (actions.size() != active.size())
      throw std::runtime_error("evaluate: the agent returned " + std::to_string(actions.size()) +
                               " actions for " + std::to_string(active.size()) + " episodes");
    std::vector<int> still;
    for (std::size_t j = 0; j < active.size(); ++j) {
      const std::size_t k = static_cast<std::size_t>(active[j]);
      try {
        worlds[k].step(actions[j]);
      } catch (const std::exception& e) {
        throw std::runtime_error(episode_name(spec, eps[k]) + " step " + std::to_string(steps) +
                                 ": " + e.what());
      }
      trackers[k].update(worlds[k], steps);
      if (trackers[k].done() || steps == spec.horizon)
        out[k] = trackers[k].outcome(steps);
      else
        still.push_back(active[j]);
    }
    active.swap(still);
  }
  return out;
}

// One episode through sim::run_episode, which records its video.
sim::Outcome run_recorded(const EvalSpec& spec, const Episode& e, Agent& agent,
                          sim::Renderer& renderer) {
  const EvalTuple& t = spec.tuples[static_cast<std::size_t>(e.tuple)];
  sim::World world(spec.scene, e.seed);
  try {
    agent.reset(0, t.instruction, e.seed);
  } catch (const std::exception& ex) {
    throw std::runtime_error("the agent's reset for " + episode_name(spec, e) + ": " + ex.what());
  }
  sim::EpisodeOptions opts;
  opts.horizon = spec.horizon;
  opts.render = agent.needs_images();
  opts.video_path = e.video;
  const std::vector<int> slot{0};
  const auto controller = [&](const sim::Observation& o) {
    const std::vector<sim::Action> a = agent.act(slot, {&o});
    if (a.size() != 1)
      throw std::runtime_error("evaluate: the agent returned " + std::to_string(a.size()) +
                               " actions for 1 episode");
    return a[0];
  };
  try {
    return sim::run_episode(world, t.task, controller, opts, &renderer);
  } catch (const std::exception& ex) {
    throw std::runtime_error(episode_name(spec, e) + ": " + ex.what());
  }
}

void put_outcome(WireWriter& w, const sim::Outcome& o) {
  w.put<std::uint8_t>(o.success);
  w.put<std::int32_t>(o.steps);
  w.put<std::int32_t>(static_cast<std::int32_t>(o.failure));
  w.put<std::int32_t>(o.failure_step.value_or(-1));
  w.put<std::uint32_t>(static_cast<std::uint32_t>(o.reached.size()));
  for (const auto& r : o.reached) w.put<std::int32_t>(r.value_or(-1));
}

sim::Outcome get_outcome(WireReader& r) {
  sim::Outcome o;
  o.success = r.get<std::uint8_t>() != 0;
  o.steps = r.get<std::int32_t>();
  o.failure = static_cast<sim::Failure>(r.get<std::int32_t>());
  if (const int s = r.get<std::int32_t>(); s >= 0) o.failure_step = s;
  o.reached.resize(r.get<std::uint32_t>());
  for (auto& x : o.reached)
    if (const int s = r.get<std::int32_t>(); s >= 0) x = s;
  return o;
}

}  // namespace

std::string tuple_name(const EvalTuple& t) {
  std::string s;
  for (const std::string& l : t.levels) s += (s.empty() ? "" : "_") + l;
  return s;
}

std::uint64_t episode_seed(std::uint64_t seed, int tuple, int trial) {
  using base::splitmix64;
  return splitmix64(splitmix64(splitmix64(seed) ^ static_cast<std::uint64_t>(tuple)) ^
                    static_cast<std::uint64_t>(trial));
}

EvalResult evaluate(const std::function<std::unique_ptr<Agent>()>& make_agent,
                    const EvalSpec& spec) {
  validate(spec);
  std::vector<Episode> episodes;
  for (int i = 0; i < static_cast<int>(spec.tuples.size()); ++i)
    for (int e = 0; e < spec.trials; ++e) {
      Episode ep;
      ep.tuple = i;
      ep.trial = e;
      ep.seed = episode_seed(spec.seed, i, e);
      if (e < spec.videos)
        ep.video = (std::filesystem::path(spec.video_dir) /
                    (tuple_name(spec.tuples[static_cast<std::size_t>(i)]) + "_" +
                     std::to_string(e) + ".mp4"))
                       .string();
      episodes.push_back(ep);
    }
  if (spec.videos > 0) std::filesystem::create_directories(spec.video_dir);
  const std::vector<Item> items = plan_items(spec, episodes);

  // Made lazily in whichever process runs the first item: each worker gets its own agent and
  // OSMesa context, and the parent makes none when it only forks.
  std::unique_ptr<Agent> agent;
  std::unique_ptr<sim::Renderer> renderer;
  const auto work = [&](int item) {
    const Item& it = items[static_cast<std::size_t>(item)];
    if (!agent) agent = make_agent();
    if (!agent) throw std::runtime_error("evaluate: make_agent returned no agent");
    if (!renderer && (it.video || agent->needs_images())) {
      const sim::CameraSpec &c = spec.scene.camera, &v = spec.scene.video;
      renderer =
          std::make_unique<sim::Renderer>(std::max(c.width, v.width), std::max(c.height, v.height));
    }
    std::vector<Episode> eps;
    for (int i : it.episodes) eps.push_back(episodes[static_cast<std::size_t>(i)]);
    const std::vector<sim::Outcome> outcomes =
        it.video ? std::vector<sim::Outcome>{run_recorded(spec, eps[0], *agent, *renderer)}
                 : run_lockstep(spec, eps, *agent, renderer.get());
    WireWriter w;
    for (const sim::Outcome& o : outcomes) put_outcome(w, o);
    return w.take();
  };
  std::optional<Progress> progress;
  if (spec.progress)
    progress.emplace("evaluate", static_cast<long>(episodes.size()), "episodes");
  else
    progress.emplace("evaluate", static_cast<long>(episodes.size()), "episodes", false);
  long done = 0, successes = 0;
  const auto arrived = [&](int item, const std::string& bytes, int) {
    const Item& it = items[static_cast<std::size_t>(item)];
    WireReader r(bytes);
    for (int e : it.episodes) {
      sim::Outcome& o = episodes[static_cast<std::size_t>(e)].outcome;
      o = get_outcome(r);
      successes += o.success;
    }
    r.expect_end();
    done += static_cast<long>(it.episodes.size());
    progress->update(done, "success " + std::to_string(100 * successes / done) + "%");
  };
  parallel_map_items(spec.jobs, static_cast<int>(items.size()), work, arrived);
  progress->finish();
  return summarize(spec, std::move(episodes));
}

}  // namespace tess::experiment
