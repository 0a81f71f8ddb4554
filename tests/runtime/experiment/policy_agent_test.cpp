// policy_agent: a random tiny policy runs through evaluate (state and rgb mode), results are
// deterministic and equal for jobs 1 and 2, and an episode's actions do not depend on which
// episodes share its batch.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>

#include "agents.hpp"
#include "policies.hpp"
#include "tess/experiment/evaluate.hpp"

namespace tess::experiment {
namespace {

const test::Space kSpace{{"cube", "cylinder"}, {"bin", "mug"}, {}};

EvalSpec short_spec(int jobs) {
  EvalSpec s;
  s.scene = kSpace.scene();
  s.tuples = kSpace.tuples();
  s.trials = 2;
  s.seed = 9;
  s.horizon = 40;
  s.jobs = jobs;
  s.batch = 3;
  s.progress = false;
  return s;
}

void expect_equal(const EvalResult& a, const EvalResult& b) {
  ASSERT_EQ(a.episodes.size(), b.episodes.size());
  for (std::size_t i = 0; i < a.episodes.size(); ++i) {
    const sim::Outcome &x = a.episodes[i].outcome, &y = b.episodes[i].outcome;
    EXPECT_TRUE(x.reached == y.reached && x.steps == y.steps && x.failure == y.failure &&
                x.failure_step == y.failure_step)
        << "episode " << i;
  }
}

TEST(PolicyAgent, StatePolicyRunsThroughEvaluateForAnyJobs) {
  const nn::Policy policy = test::random_state_policy(4, {2, 2}, true, 5);
  const auto make = [&] { return policy_agent(policy, 8); };
  const EvalResult r1 = evaluate(make, short_spec(1));
  const EvalResult again = evaluate(make, short_spec(1));
  const EvalResult r2 = evaluate(make, short_spec(2));
  ASSERT_EQ(r1.episodes.size(), 8u);
  for (const Episode& e : r1.episodes)
    EXPECT_EQ(e.outcome.steps, 40);  // a random policy succeeds at nothing
  expect_equal(r1, again);
  expect_equal(r1, r2);
}

// Wraps an agent and appends, per episode seed, a running hash of its actions, the first
// object's x and the first action component to <dir>/<seed> after each step (files survive
// the worker process).
class HashingAgent final : public Agent {
 public:
  HashingAgent(std::unique_ptr<Agent> inner, std::string dir)
      : inner_(std::move(inner)), dir_(std::move(dir)) {}
  bool needs_images() const override { return inner_->needs_images(); }
  void reset(int slot, const std::vector<int>& instruction, std::uint64_t seed) override {
    inner_->reset(slot, instruction, seed);
    seeds_[slot] = seed;
    hashes_[seed] = 1469598103934665603ull;
  }
  std::vector<sim::Action> act(const std::vector<int>& slots,
                               const std::vector<const sim::Observation*>& obs) override {
    std::vector<sim::Action> a = inner_->act(slots, obs);
    for (std::size_t k = 0; k < slots.size(); ++k) {
      const std::uint64_t seed = seeds_.at(slots[k]);
      std::uint64_t& h = hashes_[seed];
      const auto* bytes = reinterpret_cast<const unsigned char*>(a[k].data());
      for (std::size_t i = 0; i < sizeof(sim::Action); ++i) h = (h ^ bytes[i]) * 1099511628211ull;
      std::ofstream(dir_ + "/" + std::to_string(seed), std::ios::app)
          << h << " " << obs[k]->object[0] << " " << a[k][0] << "\n";
    }
    return a;
  }

 private:
  std::unique_ptr<Agent> inner_;
  std::string dir_;
  std::map<int, std::uint64_t> seeds_;
  std::map<std::uint64_t, std::uint64_t> hashes_;
};

std::map<std::string, std::string> read_hashes(const std::string& dir) {
  std::map<std::string, std::string> out;
  for (const auto& f : std::filesystem::directory_iterator(dir)) {
    std::ifstream in(f.path());
    std::getline(in, out[f.path().filename().string()]);
  }
  return out;
}

// Every episode's actions, and the state they led to, are the same for any jobs, grouping,
// and when the episode runs alone to record a video.
TEST(PolicyAgent, EpisodesDoNotDependOnJobsOrGrouping) {
  const nn::Policy policy = test::random_state_policy(4, {2, 2}, true, 5);
  const std::string root =
      (std::filesystem::temp_directory_path() / ("tess_agent_hashes_" + std::to_string(getpid())))
          .string();
  std::vector<std::map<std::string, std::string>> runs;
  const struct {
    int jobs, batch, videos;
  } configs[] = {{1, 3, 0}, {2, 3, 0}, {1, 1, 0}, {2, 8, 1}};
  for (const auto& c : configs) {
    const std::string dir = root + "/" + std::to_string(runs.size());
    std::filesystem::create_directories(dir);
    EvalSpec spec = short_spec(c.jobs);
    spec.batch = c.batch;
    spec.videos = c.videos;
    spec.video_dir = root + "/videos";
    spec.scene.video = {64, 64};
    evaluate([&] { return std::make_unique<HashingAgent>(policy_agent(policy, 8), dir); }, spec);
    runs.push_back(read_hashes(dir));
  }
  ASSERT_EQ(runs[0].size(), 8u);
  for (std::size_t i = 1; i < runs.size(); ++i)
    EXPECT_EQ(runs[i], runs[0]) << "configuration " << i;
  std::filesystem::remove_all(root);
}

TEST(PolicyAgent, RgbPolicyRunsThroughEvaluateInWorkers) {
  nn::EncoderConfig enc;
  enc.seed = 1;
  const nn::Policy policy = test::random_rgb_policy(enc, {2, 2}, 6);
  EvalSpec spec = short_spec(2);
  spec.horizon = 12;
  spec.tuples.resize(2);
  const auto make = [&] { return policy_agent(policy, 4); };
  const EvalResult r2 = evaluate(make, spec);
  spec.jobs = 1;
  expect_equal(evaluate(make, spec), r2);
}

// Episode 1 alone, in a batch of three and in a batch of five (also split over two threads)
// sees the same observations and must get the same actions, bit for bit, over several re-plans
// (execute 4 of a 16-action chunk).
TEST(PolicyAgent, ActionsDoNotDependOnTheBatch) {
  const nn::Policy policy = test::random_state_policy(4, {2, 2}, true, 7);
  const sim::SceneSpec scene = kSpace.scene();
  std::unique_ptr<Agent> three = policy_agent(policy, 4), five = policy_agent(policy, 4),
                         alone = policy_agent(policy, 4), threaded = policy_agent(policy, 4, 2);
  std::vector<sim::World> worlds;
  for (int k = 0; k < 3; ++k) {
    worlds.emplace_back(scene, 100 + k);
    three->reset(k, {k % 2, 1}, 1000 + k);
  }
  for (int k = 0; k < 5; ++k) {
    five->reset(k, {k == 3 ? 1 : 0, 1}, k == 3 ? 1001 : 50 + k);
    threaded->reset(k, {k == 3 ? 1 : 0, 1}, k == 3 ? 1001 : 50 + k);
  }
  alone->reset(5, {1, 1}, 1001);
  for (int step = 0; step < 14; ++step) {
    std::vector<sim::Observation> obs;
    for (const sim::World& w : worlds) obs.push_back(sim::observe(w, nullptr));
    const auto a = three->act({0, 1, 2}, {&obs[0], &obs[1], &obs[2]});
    const auto b = alone->act({5}, {&obs[1]});
    const auto c = five->act({0, 1, 2, 3, 4}, {&obs[0], &obs[2], &obs[0], &obs[1], &obs[2]});
    ASSERT_EQ(a.size(), 3u);
    ASSERT_EQ(c.size(), 5u);
    EXPECT_EQ(threaded->act({0, 1, 2, 3, 4}, {&obs[0], &obs[2], &obs[0], &obs[1], &obs[2]}), c)
        << "step " << step;
    EXPECT_EQ(a[1], b[0]) << "step " << step;
    EXPECT_EQ(a[1], c[3]) << "step " << step;
    EXPECT_NE(a[0], a[1]) << "step " << step;
    for (int k = 0; k < 3; ++k)
      worlds[static_cast<std::size_t>(k)].step(a[static_cast<std::size_t>(k)]);
  }
}

// Temporal ensembling against plain chunk execution on the same observations: with chunks kept
// one step it is execute 1; with uniform weights over two kept chunks, step 1's action is the
// mean of the chunk sampled at step 0 (its second action, as execute 2 runs it) and the one
// sampled at step 1 (its first, as execute 1 runs it); with steep weights the oldest chunk
// decides, as if it alone were executed.
TEST(PolicyAgent, TemporalEnsemblingAveragesKeptChunks) {
  const nn::Policy policy = test::random_state_policy(4, {2, 2}, true, 7);
  auto agent = [&](int execute, double ensemble) {
    AgentOptions o;
    o.execute = execute;
    o.ensemble = ensemble;
    std::unique_ptr<Agent> a = policy_agent(policy, o);
    a->reset(0, {1, 0}, 77);
    return a;
  };
  std::unique_ptr<Agent> plain1 = agent(1, -1), plain2 = agent(2, -1), plain16 = agent(16, -1);
  std::unique_ptr<Agent> kept1 = agent(1, 0.0), uniform2 = agent(2, 0.0), steep16 = agent(16, 50.0);
  sim::World world(kSpace.scene(), 3);
  for (int step = 0; step < 12; ++step) {
    const sim::Observation o = sim::observe(world, nullptr);
    const sim::Action p1 = plain1->act({0}, {&o})[0], p2 = plain2->act({0}, {&o})[0],
                      p16 = plain16->act({0}, {&o})[0];
    const sim::Action e1 = kept1->act({0}, {&o})[0], u2 = uniform2->act({0}, {&o})[0],
                      s16 = steep16->act({0}, {&o})[0];
    EXPECT_EQ(e1, p1) << "step " << step;
    for (std::size_t d = 0; d < p1.size(); ++d) {
      // Only at steps 0 and 1 have the agents drawn the same flow noise for those chunks.
      if (step == 0) {
        EXPECT_EQ(u2[d], p1[d]);
      } else if (step == 1) {
        EXPECT_NEAR(u2[d], 0.5 * (p2[d] + p1[d]), 1e-12) << "dim " << d;
      }
      EXPECT_NEAR(s16[d], p16[d], 1e-12) << "step " << step << ", dim " << d;
    }
    world.step(p1);
  }
}

// obs_noise moves each entity's position, and only it, by one offset for the whole episode: the
// perturbed agent acts exactly as a plain one that sees the entities moved by the offsets that
// perception_seed's stream gives. The flow noise is not touched. obs_jitter draws afresh at each
// chunk, the same for the same seed.
TEST(PolicyAgent, PerceptionErrorMovesPositionsOnly) {
  const nn::Policy policy = test::random_state_policy(4, {2, 2}, true, 7);
  const std::uint64_t seed = 77;
  auto agent = [&](double noise, double jitter) {
    AgentOptions o;
    o.execute = 1;
    o.obs_noise = noise;
    o.obs_jitter = jitter;
    std::unique_ptr<Agent> a = policy_agent(policy, o);
    a->reset(0, {1, 0}, seed);
    return a;
  };
  const double sigma = 0.05;
  base::Rng offsets(perception_seed(seed));
  std::vector<double> offset(4 * 3);
  for (double& v : offset) v = sigma * offsets.normal();
  std::unique_ptr<Agent> noisy = agent(sigma, 0), plain = agent(0, 0), clean = agent(0, 0),
                         jitter = agent(0, 0.02), jitter_again = agent(0, 0.02);
  sim::World world(kSpace.scene(), 3);
  bool jitter_moved = false;
  for (int step = 0; step < 6; ++step) {
    const sim::Observation o = sim::observe(world, nullptr);
    sim::Observation moved = o;
    for (int e = 0; e < 4; ++e)  // two objects and two receptacles, 7 numbers each
      for (int axis = 0; axis < 3; ++axis)
        moved.object[static_cast<std::size_t>(7 * e + axis)] +=
            static_cast<float>(offset[static_cast<std::size_t>(3 * e + axis)]);
    const sim::Action n = noisy->act({0}, {&o})[0], p = plain->act({0}, {&moved})[0],
                      c = clean->act({0}, {&o})[0];
    const sim::Action j = jitter->act({0}, {&o})[0], j2 = jitter_again->act({0}, {&o})[0];
    for (std::size_t d = 0; d < n.size(); ++d) {
      EXPECT_NEAR(n[d], p[d], 1e-5) << "step " << step << ", dim " << d;
      EXPECT_EQ(j[d], j2[d]) << "step " << step << ", dim " << d;
    }
    EXPECT_NE(n, c) << "step " << step;
    jitter_moved = jitter_moved || j != c;
    world.step(p);
  }
  EXPECT_TRUE(jitter_moved);
}

TEST(PolicyAgent, BadUseIsNamed) {
  const nn::Policy policy = test::random_state_policy(4, {2, 2}, true, 5);
  std::unique_ptr<Agent> agent = policy_agent(policy, 8);
  EXPECT_THROW(agent->reset(0, {0, 2}, 1), std::invalid_argument);
  EXPECT_THROW(agent->reset(0, {0}, 1), std::invalid_argument);
  const sim::World w(kSpace.scene(), 1);
  const sim::Observation o = sim::observe(w, nullptr);
  EXPECT_THROW(agent->act({3}, {&o}), std::invalid_argument);
  EXPECT_THROW(policy_agent(policy, 17), std::invalid_argument);
  AgentOptions nan_weights;
  nan_weights.ensemble = std::nan("");
  EXPECT_THROW(policy_agent(policy, nan_weights), std::invalid_argument);
  AgentOptions negative_noise;
  negative_noise.obs_noise = -0.01;
  EXPECT_THROW(policy_agent(policy, negative_noise), std::invalid_argument);
  AgentOptions infinite_jitter;
  infinite_jitter.obs_jitter = INFINITY;
  EXPECT_THROW(policy_agent(policy, infinite_jitter), std::invalid_argument);
  nn::EncoderConfig enc;
  enc.seed = 1;
  AgentOptions noise;
  noise.obs_noise = 0.01;  // patch features have no positions to move
  EXPECT_THROW(policy_agent(test::random_rgb_policy(enc, {2, 2}, 6), noise), std::invalid_argument);
  nn::Policy untrained(policy.config);
  EXPECT_THROW(policy_agent(untrained, 8), std::invalid_argument);
}

}  // namespace
}  // namespace tess::experiment
