// evaluate with scripted agents: the oracle scores 100%, an agent that ignores its instruction
// scores what chance predicts (exactly the episodes whose seed drew the right tuple), stage and
// failure counts agree with the outcomes, the same-receptacle rate, results that do not
// depend on jobs or on the lockstep grouping, and a worker killed part way whose episodes run
// again.
#include "tess/experiment/evaluate.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "agents.hpp"
#include "tess/sim/rng.hpp"

namespace tess::experiment {
namespace {

using test::OracleAgent;
using test::Space;

const Space kPickPlace{{"cube", "cylinder"}, {"bin", "mug"}, {}};
const Space kPickPlacePress{{"cube", "cylinder"}, {"bin", "plate"}, {"red", "blue"}};

EvalSpec spec_of(const Space& space, int trials, std::uint64_t seed) {
  EvalSpec s;
  s.scene = space.scene();
  s.tuples = space.tuples();
  s.trials = trials;
  s.seed = seed;
  // The oracle needs 55 to 75 steps for pick and place, a failure runs to the horizon.
  s.horizon = space.buttons.empty() ? 150 : 250;
  s.progress = false;
  s.batch = 5;
  return s;
}

std::function<std::unique_ptr<Agent>()> oracle_of(const Space& space) {
  return [space] {
    return std::make_unique<OracleAgent>(
        space.scene(), [space](const std::vector<int>& l, std::uint64_t) { return space.task(l); });
  };
}

// The tuple an instruction-blind agent does: drawn from its episode seed alone.
int blind_choice(const Space& space, std::uint64_t seed) {
  sim::Rng rng(seed ^ 0x5DEECE66Dull);
  return static_cast<int>(rng.below(space.tuples().size()));
}

std::function<std::unique_ptr<Agent>()> blind_of(const Space& space) {
  return [space] {
    return std::make_unique<OracleAgent>(
        space.scene(), [space](const std::vector<int>&, std::uint64_t seed) {
          return space.tuples()[static_cast<std::size_t>(blind_choice(space, seed))].task;
        });
  };
}

bool same_outcome(const sim::Outcome& a, const sim::Outcome& b) {
  return a.success == b.success && a.reached == b.reached && a.steps == b.steps &&
         a.failure == b.failure && a.failure_step == b.failure_step;
}

void expect_same_episodes(const EvalResult& a, const EvalResult& b) {
  ASSERT_EQ(a.episodes.size(), b.episodes.size());
  for (std::size_t i = 0; i < a.episodes.size(); ++i) {
    EXPECT_EQ(a.episodes[i].seed, b.episodes[i].seed) << i;
    EXPECT_TRUE(same_outcome(a.episodes[i].outcome, b.episodes[i].outcome))
        << "episode " << i << ": " << sim::describe(a.episodes[i].outcome, {}) << " vs "
        << sim::describe(b.episodes[i].outcome, {});
  }
}

// Per-tuple counts recomputed from the episodes.
void expect_consistent(const EvalSpec& spec, const EvalResult& r) {
  ASSERT_EQ(r.tuples.size(), spec.tuples.size());
  ASSERT_EQ(r.episodes.size(), spec.tuples.size() * static_cast<std::size_t>(spec.trials));
  long ok = 0;
  for (std::size_t i = 0; i < spec.tuples.size(); ++i) {
    const TupleResult& t = r.tuples[i];
    EXPECT_EQ(t.episodes, spec.trials);
    int successes = 0, failures = 0;
    std::vector<int> reached(spec.tuples[i].task.size(), 0);
    for (const Episode& e : r.episodes) {
      if (e.tuple != static_cast<int>(i)) continue;
      successes += e.outcome.success;
      for (std::size_t s = 0; s < reached.size(); ++s)
        reached[s] += e.outcome.reached[s].has_value();
    }
    for (int f : t.failures) failures += f;
    EXPECT_EQ(t.successes, successes);
    EXPECT_EQ(t.stage_reached, reached);
    EXPECT_EQ(failures, t.episodes);
    EXPECT_EQ(t.failures[static_cast<std::size_t>(sim::Failure::none)], t.successes);
    for (std::size_t s = 1; s < reached.size(); ++s)
      EXPECT_LE(t.stage_reached[s], t.stage_reached[s - 1]);
    if (!reached.empty()) {
      EXPECT_EQ(t.stage_reached.back(), t.successes);
    }
    ok += successes;
  }
  EXPECT_DOUBLE_EQ(r.total,
                   100.0 * static_cast<double>(ok) / static_cast<double>(r.episodes.size()));
}

TEST(Evaluate, OracleScoresEverythingOnPickAndPlace) {
  EvalSpec spec = spec_of(kPickPlace, 3, 11);
  spec.tuples[0].in_train = spec.tuples[3].in_train = true;
  const EvalResult r = evaluate(oracle_of(kPickPlace), spec);
  expect_consistent(spec, r);
  EXPECT_EQ(r.total, 100);
  EXPECT_EQ(r.id, 100);
  EXPECT_EQ(r.ood, 100);
  EXPECT_TRUE(std::isnan(r.same_receptacle_rate));  // no task places twice
}

TEST(Evaluate, OracleScoresEverythingOnPickPlacePressForAnyJobs) {
  const EvalSpec spec = spec_of(kPickPlacePress, 2, 5);
  EvalSpec two = spec;
  two.jobs = 2;
  const EvalResult r1 = evaluate(oracle_of(kPickPlacePress), spec);
  const EvalResult r2 = evaluate(oracle_of(kPickPlacePress), two);
  expect_consistent(spec, r1);
  EXPECT_EQ(r1.total, 100);
  EXPECT_TRUE(std::isnan(r1.id));  // no training tuples
  EXPECT_EQ(r1.ood, 100);
  expect_same_episodes(r1, r2);
  errno = 0;
  EXPECT_TRUE(waitpid(-1, nullptr, WNOHANG) == -1 && errno == ECHILD);
}

// The blind agent succeeds exactly when its seed drew the episode's own tuple; over 48
// episodes of 4 tuples the count must also lie where Binomial(48, 1/4) puts 99.9% of its mass.
TEST(Evaluate, InstructionBlindAgentScoresChance) {
  const EvalSpec spec = spec_of(kPickPlace, 12, 3);
  EvalSpec two = spec;
  two.jobs = 2;
  two.batch = 7;
  const EvalResult r = evaluate(blind_of(kPickPlace), spec);
  expect_consistent(spec, r);
  int successes = 0, right_object = 0;
  for (const Episode& e : r.episodes) {
    const int drawn = blind_choice(kPickPlace, e.seed);
    EXPECT_EQ(e.outcome.success, drawn == e.tuple) << "tuple " << e.tuple << " trial " << e.trial;
    const bool same_object = drawn / 2 == e.tuple / 2;
    EXPECT_EQ(e.outcome.reached[0].has_value(), same_object)
        << "tuple " << e.tuple << " trial " << e.trial;
    if (!same_object) {
      EXPECT_EQ(e.outcome.failure, sim::Failure::wrong_object);
    } else if (drawn != e.tuple) {
      EXPECT_EQ(e.outcome.failure, sim::Failure::wrong_receptacle);
    }
    successes += e.outcome.success;
    right_object += same_object;
  }
  // The central 99.9% of Binomial(48, 0.25), from its exact cumulative distribution.
  const int n = 48;
  std::vector<double> cdf(n + 1);
  double acc = 0;
  for (int k = 0; k <= n; ++k) {
    acc += std::exp(std::lgamma(n + 1.0) - std::lgamma(k + 1.0) - std::lgamma(n - k + 1.0) +
                    k * std::log(0.25) + (n - k) * std::log(0.75));
    cdf[static_cast<std::size_t>(k)] = acc;
  }
  int lo = 0, hi = n;
  while (cdf[static_cast<std::size_t>(lo)] < 0.0005) ++lo;
  while (hi > 0 && cdf[static_cast<std::size_t>(hi - 1)] > 0.9995) --hi;
  EXPECT_GE(successes, lo);
  EXPECT_LE(successes, hi);
  EXPECT_GT(successes, 0);
  EXPECT_LT(successes, n);
  EXPECT_DOUBLE_EQ(r.total, 100.0 * successes / n);
  int reached0 = 0;
  for (const TupleResult& t : r.tuples) reached0 += t.stage_reached[0];
  EXPECT_EQ(reached0, right_object);
  expect_same_episodes(r, evaluate(blind_of(kPickPlace), two));
}

// Two-stage tuples done with the receptacles swapped: every first placement puts o1 where o2
// belongs, a 100% same-receptacle rate; the oracle itself scores 0%.
TEST(Evaluate, SameReceptacleRateOfTheTwoStageTask) {
  const std::vector<std::string> objects{"cube", "cylinder"}, receptacles{"bin", "mug"};
  EvalSpec spec;
  spec.scene = sim::select_scene(objects, receptacles, {});
  for (int o = 0; o < 2; ++o)
    for (int c = 0; c < 2; ++c) {
      EvalTuple t;
      t.instruction = {o, c};
      t.levels = {objects[o], receptacles[c]};
      t.task =
          sim::two_stage_pick_place(objects[o], receptacles[1 - c], objects[1 - o], receptacles[c]);
      t.in_train = o == c;
      spec.tuples.push_back(t);
    }
  spec.trials = 2;
  spec.horizon = 500;
  spec.progress = false;
  const auto agent_doing = [&](bool swapped) {
    return [&, swapped] {
      return std::make_unique<OracleAgent>(
          spec.scene, [&, swapped](const std::vector<int>& l, std::uint64_t) {
            const int o = l[0], c = l[1];
            const std::string& c1 = receptacles[swapped ? c : 1 - c];
            const std::string& c2 = receptacles[swapped ? 1 - c : c];
            return sim::two_stage_pick_place(objects[o], c1, objects[1 - o], c2);
          });
    };
  };
  const EvalResult good = evaluate(agent_doing(false), spec);
  expect_consistent(spec, good);
  EXPECT_EQ(good.total, 100);
  EXPECT_EQ(good.same_receptacle_rate, 0);
  for (const TupleResult& t : good.tuples) EXPECT_EQ(t.first_placements, t.episodes);
  const EvalResult bad = evaluate(agent_doing(true), spec);
  expect_consistent(spec, bad);
  EXPECT_EQ(bad.total, 0);
  EXPECT_EQ(bad.same_receptacle_rate, 100);
  EXPECT_EQ(bad.same_receptacle_id, 100);
  EXPECT_EQ(bad.same_receptacle_ood, 100);
  for (const TupleResult& t : bad.tuples)
    EXPECT_EQ(t.failures[static_cast<std::size_t>(sim::Failure::same_receptacle)], t.episodes);
}

// Lockstep episodes share a process and interleave their ODE worlds; each must end exactly as
// it does alone in sim::run_oracle_episode.
TEST(Evaluate, LockstepEpisodesMatchSingleEpisodes) {
  EvalSpec spec = spec_of(kPickPlace, 2, 21);
  spec.batch = 8;
  const EvalResult r = evaluate(oracle_of(kPickPlace), spec);
  sim::EpisodeOptions opts;
  opts.horizon = spec.horizon;
  for (const Episode& e : r.episodes) {
    const sim::Task& task = spec.tuples[static_cast<std::size_t>(e.tuple)].task;
    EXPECT_TRUE(same_outcome(e.outcome, sim::run_oracle_episode(spec.scene, e.seed, task, opts)))
        << "tuple " << e.tuple << " trial " << e.trial;
  }
}

TEST(Evaluate, VideosOfTheFirstTrials) {
  EvalSpec spec = spec_of(kPickPlace, 2, 4);
  spec.tuples.resize(2);
  spec.videos = 1;
  spec.scene.video = {64, 64};
  spec.video_dir =
      (std::filesystem::temp_directory_path() / ("tess_eval_videos_" + std::to_string(getpid())))
          .string();
  const EvalResult r = evaluate(oracle_of(kPickPlace), spec);
  for (const Episode& e : r.episodes) {
    if (e.trial == 0) {
      EXPECT_EQ(e.video, spec.video_dir + "/" +
                             tuple_name(spec.tuples[static_cast<std::size_t>(e.tuple)]) + "_0.mp4");
      EXPECT_GT(std::filesystem::file_size(e.video), 1000u) << e.video;
    } else {
      EXPECT_EQ(e.video, "");
    }
  }
  EXPECT_EQ(r.total, 100);
  std::filesystem::remove_all(spec.video_dir);
}

TEST(Evaluate, BadSpecsAreNamed) {
  EvalSpec spec = spec_of(kPickPlace, 1, 0);
  spec.tuples[1].task = {sim::pick("banana")};
  try {
    evaluate(oracle_of(kPickPlace), spec);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("tuple 1 (cube_mug)"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("banana"), std::string::npos) << e.what();
  }
  spec = spec_of(kPickPlace, 0, 0);
  EXPECT_THROW(evaluate(oracle_of(kPickPlace), spec), std::invalid_argument);
}

// An agent that fails on one episode: the error names the item, the tuple and the trial.
TEST(Evaluate, AgentErrorsNameTheEpisode) {
  EvalSpec spec = spec_of(kPickPlace, 2, 0);
  spec.jobs = 2;
  spec.batch = 1;
  const std::uint64_t bad = episode_seed(spec.seed, 2, 1);
  const auto make = [&] {
    return std::make_unique<OracleAgent>(
        spec.scene, [&](const std::vector<int>& l, std::uint64_t seed) -> sim::Task {
          if (seed == bad) return {sim::pick("cube"), sim::press("nowhere")};
          return kPickPlace.task(l);
        });
  };
  try {
    evaluate(make, spec);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(
                  "item 5: the agent's reset for tuple 2 (cylinder_bin) trial 1: "),
              std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("nowhere"), std::string::npos) << e.what();
  }
}

// A worker that kills itself with SIGKILL in the middle of its episodes, once (a marker file
// remembers it across processes): its episodes run again in a new worker, and the result equals
// an undisturbed run's.
TEST(Evaluate, AWorkerKilledPartWayIsReplacedAndItsEpisodesRunAgain) {
  EvalSpec spec = spec_of(kPickPlace, 6, 4);
  spec.jobs = 2;
  spec.batch = 3;
  const EvalResult undisturbed = evaluate(blind_of(kPickPlace), spec);

  const std::string marker = (std::filesystem::temp_directory_path() /
                              ("tess_killed_worker_" + std::to_string(::getpid())))
                                 .string();
  std::filesystem::remove(marker);
  const pid_t parent = ::getpid();
  const std::uint64_t victim = episode_seed(spec.seed, 2, 4);
  const auto make = [&] {
    return std::make_unique<OracleAgent>(
        spec.scene, [&](const std::vector<int>&, std::uint64_t seed) {
          if (seed == victim && ::getpid() != parent && !std::filesystem::exists(marker)) {
            std::ofstream(marker) << ::getpid() << "\n";
            raise(SIGKILL);
          }
          return kPickPlace.tuples()[static_cast<std::size_t>(blind_choice(kPickPlace, seed))].task;
        });
  };
  const EvalResult r = evaluate(make, spec);
  EXPECT_TRUE(std::filesystem::exists(marker)) << "no worker was killed";
  std::filesystem::remove(marker);
  expect_consistent(spec, r);
  expect_same_episodes(r, undisturbed);
  EXPECT_EQ(r.total, undisturbed.total);
  errno = 0;
  EXPECT_TRUE(waitpid(-1, nullptr, WNOHANG) == -1 && errno == ECHILD);
}

TEST(Evaluate, EpisodeSeedsDifferAndRepeat) {
  EXPECT_EQ(episode_seed(1, 2, 3), episode_seed(1, 2, 3));
  EXPECT_NE(episode_seed(1, 2, 3), episode_seed(1, 3, 2));
  EXPECT_NE(episode_seed(1, 2, 3), episode_seed(2, 2, 3));
  EXPECT_NE(episode_seed(0, 0, 1), episode_seed(0, 1, 0));
}

}  // namespace
}  // namespace tess::experiment
