// What the demos stage records in its dataset for the stages after it (training, the pose
// encoder's pretraining): written into the file's attributes by dataset_info() and read back by
// demos_facts(), the one place that knows their names.
#pragma once
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "tess/data/dataset.hpp"
#include "tess/planner/planner.hpp"
#include "tess/sim/episode.hpp"
#include "tess/sim/scene.hpp"

namespace tess::experiment {

// The levels a policy is told, slot by slot.
using Vocabulary = std::vector<std::vector<std::string>>;

// The levels of `names` (one per slot) in `vocab`; throws std::invalid_argument naming the slot
// when a name is not in it or the slot counts differ. The one check of instruction levels.
std::vector<int> vocabulary_levels(const Vocabulary& vocab, const std::vector<std::string>& names);

// "cube|mug|red": a tuple's level names as the key of its instruction.
std::string tuple_key(const std::vector<std::string>& levels);

struct DemosFacts {
  std::string task;
  sim::SceneSpec scene;         // level names, table, yaw limit, sleep, camera
  sim::EpisodeOptions episode;  // horizon, and render: whether demos have images
  planner::PlannerSettings planner;
  Vocabulary vocab;
  std::map<std::string, std::vector<std::string>> instructions;  // tuple_key -> names
  int entities() const;  // objects, receptacles and buttons: the state tokens
};

// robomimic's env_args: what environment, with which settings, the demos come from.
nlohmann::json env_args(const DemosFacts& f);
// The file attributes of a dataset of these facts made under `key`.
data::DatasetInfo dataset_info(const DemosFacts& f, const std::string& key);

// The facts of an opened dataset; throws data::DataError naming the file when its attributes
// are missing or malformed (a file not made by demos()). Only what the later stages read is
// filled in: task, scene, episode.horizon and render, vocab and instructions.
DemosFacts demos_facts(const data::Dataset& d);
// The same from the attributes of the dataset file at `path` (which need not exist yet).
DemosFacts demos_facts(const data::DatasetInfo& info, const std::string& path);

}  // namespace tess::experiment
