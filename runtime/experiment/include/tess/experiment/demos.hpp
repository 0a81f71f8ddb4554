// The demos of a design as stages: the demos are cut into shards of kShardDemos, each shard one
// stage that plans its demos into a shard file; the shards are then merged into the dataset.
// Shards on disk from an interrupted run are kept, so a rerun makes only the missing ones.
#pragma once
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "tess/data/dataset.hpp"
#include "tess/experiment/cache.hpp"
#include "tess/experiment/demos_facts.hpp"
#include "tess/sim/stages.hpp"

namespace tess::experiment {

inline constexpr int kShardDemos = 8;  // demos per shard: the unit of resuming an interrupted run

// One demo to plan: a tuple's k-th demonstration.
struct DemoJob {
  std::vector<std::string> tuple;        // level names
  std::vector<std::string> instruction;  // the names the policy is told
  sim::Task stages;
  std::uint64_t seed = 0;
};

// Everything demos() was asked for: the facts its dataset records and every demo to plan.
struct DemosRequest {
  DemosFacts facts;                  // task, scene, episode, planner, vocab, instructions
  std::vector<std::string> factors;  // factor names of the tuples
  std::vector<DemoJob> jobs;         // in dataset order
};

// The stage of one shard: plans `jobs` into the shard file with the dataset's attributes.
struct DemoShard {
  std::string task;
  std::vector<std::string> factors;
  sim::SceneSpec scene;
  planner::PlannerSettings settings;
  sim::EpisodeOptions episode;
  std::vector<DemoJob> jobs;
  data::DatasetInfo info;
};

// The stage that merges a dataset's shard files, in order, into the dataset.
struct DemoMerge {
  std::vector<std::string> shards;
  data::DatasetInfo info;
};

// The description the dataset's cache key is made of (the env_args, every job and the factors).
std::string describe(const DemosRequest& r);

// Plans the shard's demos and writes its file, atomically.
void run_demo_shard(const DemoShard& shard, const std::filesystem::path& output);
// Merges the shards into `output`, atomically.
void run_demo_merge(const DemoMerge& merge, const std::filesystem::path& output);

// The dataset of `r`: from the cache, or made shard by shard (missing shards in parallel
// workers) and merged. Another run making the same file is waited for.
std::filesystem::path make_demos(const StageContext& context, const DemosRequest& r);

}  // namespace tess::experiment
