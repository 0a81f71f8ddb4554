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

#include "tess/nn/policy.hpp"
#include "tess/sim/episode.hpp"

namespace tess::experiment {

// Acts for a batch of episodes run in lockstep: obs[k] is episode k's observation (with images
// when needs_images()); returns one action per episode. Policy inference is batched this way.
class Agent {
 public:
  virtual ~Agent() = default;
  virtual bool needs_images() const = 0;
  // Called once per episode before its first step: its instruction levels and episode index.
  virtual void reset(int slot, const std::vector<int>& instruction, std::uint64_t seed) = 0;
  virtual std::vector<sim::Action> act(const std::vector<int>& slots,
                                       const std::vector<const sim::Observation*>& obs) = 0;
};

// The policy as an agent: rgb (frozen encoder features) or state tokens from the observation,
// a chunk sampled for every episode whose queue is empty, the first `execute` actions run before
// re-planning. Made in each worker from the policy.
std::unique_ptr<Agent> policy_agent(const nn::Policy& policy, int execute = 8, int threads = 1);

// The nn observation column of one step (rgb: encoder tokens of both cameras; state: entity
// pose tokens), the same function training data goes through.
Eigen::VectorXf observation_tokens(const nn::Policy& policy, const sim::Observation& obs);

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
  std::uint64_t seed = 0;   // episode e of tuple i uses a seed derived from (seed, i, e)
  int horizon = 500;
  int jobs = 1;
  int videos = 0;           // recorded episodes per tuple (the first `videos` trials)
  std::string video_dir;    // where "<tuple>_<trial>.mp4" go
  bool progress = true;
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
};

struct EvalResult {
  std::vector<Episode> episodes;     // tuple-major, trial-minor
  std::vector<TupleResult> tuples;   // parallel to EvalSpec::tuples
  double total = 0, id = 0, ood = 0; // success percent over all / train / held-out tuples
                                     // (NaN when the set is empty)
  // Two-stage task: of the episodes whose first placement happened (stage 1 reached), the
  // percent whose first object ended where the second belongs (Failure::same_receptacle).
  double same_receptacle_rate = 0;
};

// `make_agent` is called once in each worker process.
EvalResult evaluate(const std::function<std::unique_ptr<Agent>()>& make_agent, const EvalSpec& spec);

}  // namespace tess::experiment
