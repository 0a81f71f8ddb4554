// Closed-loop evaluation of an agent (a trained policy, or a scripted one in tests) on every
// tuple of a test set, trials episodes each, in parallel workers; and the metrics of the paper.
// CONTRACT (see dataset.hpp's note).
#pragma once
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "tess/experiment/tokens.hpp"
#include "tess/nn/policy.hpp"
#include "tess/nn/sampler.hpp"
#include "tess/sim/episode.hpp"

namespace tess::experiment {

// Acts for a batch of episodes run in lockstep: obs[k] is the observation of the episode in
// slots[k] (with images when needs_images()); returns one action per episode, in that order.
// Policy inference is batched this way.
class Agent {
 public:
  virtual ~Agent() = default;
  virtual bool needs_images() const = 0;
  // Called once per episode before its first step: the slot it occupies from now on (slots are
  // reused by later episodes), its instruction levels and its episode seed. Seed any randomness
  // of the episode from `seed` alone, so that results do not depend on batching or workers.
  virtual void reset(int slot, const std::vector<int>& instruction, std::uint64_t seed) = 0;
  virtual std::vector<sim::Action> act(const std::vector<int>& slots,
                                       const std::vector<const sim::Observation*>& obs) = 0;
};

// The policy as an agent: rgb (frozen encoder features) or state tokens from the observation,
// a chunk sampled for every episode whose queue is empty, the first `execute` actions run before
// re-planning. Made in each worker from the policy (it keeps its own copy of the weights, the
// EMA ones when the policy has them and sample.use_ema). Each episode's flow noise comes from
// its own Rng seeded by reset()'s seed, so an episode's actions do not depend on the episodes
// sharing its batch: the batch is padded to whole GEMM panels (a multiple of 4 episodes), since
// Eigen rounds a column in a partial panel differently. `threads` > 1 splits a batch over that
// many model replicas (OpenMP), in whole panels too.
struct AgentOptions {
  int execute = 8;           // actions of a chunk run before the next chunk is sampled
  nn::SampleOptions sample;  // integration steps, EMA weights, replicas
  // Temporal ensembling (ACT, Zhao et al. 2023) when >= 0: a chunk is sampled every step, and
  // the action run is the mean of every kept chunk's action for this step, the i-th oldest
  // weighted exp(-ensemble * i). `execute` is then how many steps a chunk is kept.
  double ensemble = -1;
  // Perception error, to ask how accurate a camera's estimates must be. Each entity's position
  // (the first 3 numbers of its pose token; state and pose-encoder policies) is read `obs_noise`
  // metres off, per axis rms, one offset per entity and episode, plus `obs_jitter` metres of
  // fresh noise whenever a chunk is sampled. Drawn from the episode's seed, not its flow noise.
  double obs_noise = 0;
  double obs_jitter = 0;
};
// The seed of an episode's perception error stream (obs_noise's offsets, entity by entity and
// x, y, z, each a normal draw times obs_noise; then obs_jitter's draws, chunk by chunk).
std::uint64_t perception_seed(std::uint64_t episode_seed);
std::unique_ptr<Agent> policy_agent(const nn::Policy& policy, int execute = 8, int threads = 1);
std::unique_ptr<Agent> policy_agent(const nn::Policy& policy, const AgentOptions& options);

// observation_tokens (the nn observation column of one step, the same function training data
// goes through) is declared in tokens.hpp.

struct EvalTuple {
  std::vector<std::string> levels;  // the tuple, level names (for tables)
  sim::Task task;                   // what the tracker judges
  std::vector<int> instruction;     // the levels the agent is told
  bool in_train = false;            // ID when true
};

struct EvalSpec {
  sim::SceneSpec scene;
  std::vector<EvalTuple> tuples;
  int trials = 10;
  std::uint64_t seed = 0;  // episode e of tuple i uses a seed derived from (seed, i, e)
  int horizon = 500;
  int jobs = 1;
  int videos = 0;         // recorded episodes per tuple (the first `videos` trials)
  std::string video_dir;  // where "<tuple>_<trial>.mp4" go
  bool progress = true;
  // Episodes run in lockstep in one worker (one batched inference call per step); episodes that
  // record a video run alone. The grouping never depends on jobs.
  int batch = 16;
};

struct Episode {
  int tuple = 0, trial = 0;
  std::uint64_t seed = 0;
  sim::Outcome outcome;
  std::string video;  // path or empty
};

struct TupleResult {
  int episodes = 0, successes = 0;
  std::vector<int> stage_reached;  // per stage, episodes that reached it
  std::vector<int> failures;       // per sim::Failure value, episodes that ended that way
  // Episodes whose first object came to rest in a receptacle after its pick (into the right
  // one, stage 1 reached, or a wrong one: Failure::wrong_receptacle or same_receptacle), in a
  // task with two placements; the denominator of the same-receptacle rate.
  int first_placements = 0;
};

struct EvalResult {
  std::vector<Episode> episodes;      // tuple-major, trial-minor
  std::vector<TupleResult> tuples;    // parallel to EvalSpec::tuples
  double total = 0, id = 0, ood = 0;  // success percent over all / train / held-out tuples
                                      // (NaN when the set is empty)
  // Two-stage task (the paper's same-container violation: o1 put into c2, given a first
  // placement): of the episodes whose first object was placed into some receptacle
  // (TupleResult::first_placements), the percent whose first object ended where the second
  // belongs (Failure::same_receptacle). Over all, train and held-out tuples; NaN when no
  // episode had a first placement (or no task has two placements).
  double same_receptacle_rate = 0;
  double same_receptacle_id = 0, same_receptacle_ood = 0;
};

// "cube_mug_red": a tuple's levels joined, the stem of its video files.
std::string tuple_name(const EvalTuple& t);

// The seed of episode `trial` of tuple `tuple` (splitmix64 mixing of the three numbers).
std::uint64_t episode_seed(std::uint64_t seed, int tuple, int trial);

// The per-tuple counts and the percentages from finished episodes (tuple-major, trial-minor),
// e.g. episodes read back from a cache.
EvalResult summarize(const EvalSpec& spec, std::vector<Episode> episodes);

// `make_agent` is called once in each worker process.
EvalResult evaluate(const std::function<std::unique_ptr<Agent>()>& make_agent,
                    const EvalSpec& spec);

}  // namespace tess::experiment
