// The evaluate stage: every tuple of a test design rolled out by trained policies (one run per
// policy, one policy per training seed) or by the scripted oracle, summarised into a result.
#pragma once
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "tess/experiment/cache.hpp"
#include "tess/experiment/evaluate.hpp"
#include "tess/experiment/result.hpp"

namespace tess::experiment {

// A policy checkpoint the stage evaluates. `loaded` is the policy already in memory when the
// stage runs where it was built; a spec file holds only the path and key.
struct PolicyInput {
  std::string path;  // the checkpoint (its sidecar "<path>.json" beside it)
  std::string key;   // the cache key of how it was made
  std::shared_ptr<const nn::Policy> loaded;
};

struct Evaluation {
  EvalSpec spec;                      // scene, tuples, trials, seed, horizon, videos, video_dir
  AgentOptions agent;                 // how a policy's chunks become actions
  std::vector<PolicyInput> policies;  // empty: the oracle
  ResultData base;  // task, label, factors, stage names, tuples (with seen), budget, trials
};

// The description its cache key is made of: policy keys, task, tuples, trials, seed, horizon,
// videos, label, and the agent options that differ from the defaults (so that results cached
// before those options existed keep their keys).
std::string describe(const Evaluation& e);

// Runs every policy (or the oracle) over the test tuples in `jobs` workers and writes the
// result JSON to `output`.
ResultData run_evaluation(const Evaluation& e, const std::filesystem::path& output, int jobs);

// The result of `e`: from the cache, or made (another run making it is waited for).
ResultData evaluation_result(const StageContext& context, Evaluation e);

}  // namespace tess::experiment
