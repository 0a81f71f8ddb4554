// The JSON forms of the simulator's and planner's plain values that stage spec files hold:
// written by one function each and read back by its twin, numbers exactly (nlohmann writes the
// shortest text that reads back to the same double).
#pragma once
#include <nlohmann/json.hpp>

#include "tess/data/dataset.hpp"
#include "tess/experiment/evaluate.hpp"
#include "tess/nn/config.hpp"
#include "tess/nn/train.hpp"
#include "tess/planner/planner.hpp"
#include "tess/sim/episode.hpp"
#include "tess/sim/scene.hpp"
#include "tess/sim/stages.hpp"

namespace tess::experiment::spec {

using nlohmann::json;

json scene(const sim::SceneSpec& s);  // level names, table, yaw, sleep, cameras
sim::SceneSpec scene(const json& j);

json task(const sim::Task& t);
sim::Task task(const json& j);

json planner(const planner::PlannerSettings& s);
planner::PlannerSettings planner(const json& j);

json episode(const sim::EpisodeOptions& o);  // horizon, render, stop_on_success (no video)
sim::EpisodeOptions episode(const json& j);

json info(const data::DatasetInfo& i);
data::DatasetInfo info(const json& j);

json agent(const AgentOptions& a);
AgentOptions agent(const json& j);

json config(const nn::PolicyConfig& c);
nn::PolicyConfig config(const json& j);

json options(const nn::TrainOptions& o);  // the schedule, not the callbacks or checkpoint path
nn::TrainOptions options(const json& j);

json tuple(const EvalTuple& t);
EvalTuple tuple(const json& j);

}  // namespace tess::experiment::spec
