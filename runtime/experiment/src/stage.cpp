// Stages: their spec files and the function that runs each kind.
#include "tess/experiment/stage.hpp"

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "spec_json.hpp"
#include "tess/base/atomic_file.hpp"
#include "tess/data/dataset.hpp"
#include "tess/experiment/cache_lock.hpp"
#include "tess/experiment/policy_file.hpp"
#include "tess/nn/checkpoint.hpp"

namespace tess::experiment {

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

constexpr const char* kSpecFormat = "tessera-stage-1";

json job_json(const DemoJob& j) {
  return {{"tuple", j.tuple},
          {"instruction", j.instruction},
          {"stages", spec::task(j.stages)},
          {"seed", j.seed}};
}

DemoJob job_from(const json& j) {
  DemoJob job;
  job.tuple = j.at("tuple").get<std::vector<std::string>>();
  job.instruction = j.at("instruction").get<std::vector<std::string>>();
  job.stages = spec::task(j.at("stages"));
  job.seed = j.at("seed").get<std::uint64_t>();
  return job;
}

json inputs_json(const DemoShard& s) {
  json jobs = json::array();
  for (const DemoJob& j : s.jobs) jobs.push_back(job_json(j));
  return {{"task", s.task},
          {"factors", s.factors},
          {"scene", spec::scene(s.scene)},
          {"planner", spec::planner(s.settings)},
          {"episode", spec::episode(s.episode)},
          {"jobs", jobs},
          {"info", spec::info(s.info)}};
}

DemoShard shard_from(const json& j) {
  DemoShard s;
  s.task = j.at("task");
  s.factors = j.at("factors").get<std::vector<std::string>>();
  s.scene = spec::scene(j.at("scene"));
  s.settings = spec::planner(j.at("planner"));
  s.episode = spec::episode(j.at("episode"));
  for (const json& job : j.at("jobs")) s.jobs.push_back(job_from(job));
  s.info = spec::info(j.at("info"));
  return s;
}

json inputs_json(const DemoMerge& m) {
  return {{"shards", m.shards}, {"info", spec::info(m.info)}};
}

DemoMerge merge_from(const json& j) {
  return {j.at("shards").get<std::vector<std::string>>(), spec::info(j.at("info"))};
}

json inputs_json(const PosePretraining& p) {
  return {{"data", p.data},         {"data_key", p.data_key}, {"height", p.height},
          {"width", p.width},       {"entities", p.entities}, {"steps", p.steps},
          {"layouts", p.layouts},   {"grasps", p.grasps},     {"channels", p.channels},
          {"features", p.features}, {"hidden", p.hidden},     {"near_weight", p.near_weight}};
}

PosePretraining pretraining_from(const json& j) {
  return {j.at("data"),     j.at("data_key"), j.at("height"),  j.at("width"),
          j.at("entities"), j.at("steps"),    j.at("layouts"), j.at("grasps"),
          j.at("channels"), j.at("features"), j.at("hidden"),  j.at("near_weight")};
}

json inputs_json(const Training& t) {
  return {{"finetune", t.finetune},
          {"description", t.description},
          {"data", t.data},
          {"obs", t.obs},
          {"pose_encoder", t.pose_encoder},
          {"supervision", {t.supervision_weight, t.supervision_layouts, t.supervision_grasps}},
          {"true_poses", t.true_poses},
          {"config", spec::config(t.config)},
          {"options", spec::options(t.options)},
          {"base", t.base}};
}

Training training_from(const json& j) {
  Training t;
  t.finetune = j.at("finetune");
  t.description = j.at("description");
  t.data = j.at("data");
  t.obs = j.at("obs");
  t.pose_encoder = j.at("pose_encoder");
  t.supervision_weight = j.at("supervision").at(0);
  t.supervision_layouts = j.at("supervision").at(1);
  t.supervision_grasps = j.at("supervision").at(2);
  t.true_poses = j.at("true_poses");
  if (!t.finetune) t.config = spec::config(j.at("config"));
  t.options = spec::options(j.at("options"));
  t.base = j.at("base");
  return t;
}

json inputs_json(const Evaluation& e) {
  // The base's summary numbers are recomputed when it is read back, so they are written so too.
  ResultData base = e.base;
  finish(base);
  json tuples = json::array(), policies = json::array();
  for (const EvalTuple& t : e.spec.tuples) tuples.push_back(spec::tuple(t));
  for (const PolicyInput& p : e.policies) policies.push_back({{"path", p.path}, {"key", p.key}});
  const EvalSpec& s = e.spec;
  return {{"scene", spec::scene(s.scene)},
          {"tuples", tuples},
          {"trials", s.trials},
          {"seed", s.seed},
          {"horizon", s.horizon},
          {"videos", s.videos},
          {"video_dir", s.video_dir},
          {"batch", s.batch},
          {"progress", s.progress},
          {"agent", spec::agent(e.agent)},
          {"policies", policies},
          {"base", json::parse(to_json(base))}};
}

Evaluation evaluation_from(const json& j, const std::string& path) {
  Evaluation e;
  EvalSpec& s = e.spec;
  s.scene = spec::scene(j.at("scene"));
  for (const json& t : j.at("tuples")) s.tuples.push_back(spec::tuple(t));
  s.trials = j.at("trials");
  s.seed = j.at("seed").get<std::uint64_t>();
  s.horizon = j.at("horizon");
  s.videos = j.at("videos");
  s.video_dir = j.at("video_dir");
  s.batch = j.at("batch");
  s.progress = j.at("progress");
  e.agent = spec::agent(j.at("agent"));
  for (const json& p : j.at("policies")) e.policies.push_back({p.at("path"), p.at("key"), nullptr});
  e.base = result_from_json(j.at("base").dump(), path);
  return e;
}

}  // namespace

const char* Stage::kind() const {
  if (std::holds_alternative<DemoShard>(inputs)) return "demos";
  if (std::holds_alternative<DemoMerge>(inputs)) return "merge";
  if (std::holds_alternative<PosePretraining>(inputs)) return "pretrain";
  if (const auto* t = std::get_if<Training>(&inputs)) return t->finetune ? "finetune" : "train";
  return "evaluate";
}

Stage make_stage(DemoShard shard, fs::path output) {
  Stage s;
  s.key = cache_key(inputs_json(shard).dump());
  s.inputs = std::move(shard);
  s.output = std::move(output);
  return s;
}

Stage make_stage(DemoMerge merge, fs::path output) {
  Stage s;
  s.key = merge.info.key;
  s.inputs = std::move(merge);
  s.output = std::move(output);
  return s;
}

Stage make_stage(PosePretraining p, const StageContext& context) {
  Stage s;
  s.key = cache_key(describe(p));
  s.output = context.cache_dir() / ("encoder-" + s.key + ".tenc");
  s.inputs = std::move(p);
  return s;
}

Stage make_stage(Training t, const StageContext& context) {
  Stage s;
  s.key = cache_key(t.description);
  s.output = context.cache_dir() / ((t.finetune ? "finetune-" : "policy-") + s.key + ".tpol");
  s.inputs = std::move(t);
  return s;
}

Stage make_stage(Evaluation e, const StageContext& context) {
  Stage s;
  s.key = cache_key(describe(e));
  s.output = context.cache_dir() / ("result-" + s.key + ".json");
  e.spec.video_dir = (context.out_dir / "videos" / s.key).string();
  s.inputs = std::move(e);
  return s;
}

void run(const Stage& stage, const StageContext& context) {
  if (stage.output.has_parent_path()) fs::create_directories(stage.output.parent_path());
  if (const auto* shard = std::get_if<DemoShard>(&stage.inputs))
    run_demo_shard(*shard, stage.output);
  else if (const auto* m = std::get_if<DemoMerge>(&stage.inputs))
    run_demo_merge(*m, stage.output);
  else if (const auto* p = std::get_if<PosePretraining>(&stage.inputs))
    run_pose_pretraining(*p, stage.output);
  else if (const auto* t = std::get_if<Training>(&stage.inputs))
    run_training(*t, stage.key, stage.output, nullptr);
  else
    run_evaluation(std::get<Evaluation>(stage.inputs), stage.output, context.jobs);
}

bool run_locked(const Stage& stage, const StageContext& context) {
  const auto lock = lock_unless_made(
      stage.output, stage.kind(), [&] { return made(stage); }, context.interrupt);
  if (!lock) return false;
  for (const char* suffix : {"", ".json", ".partial"})
    lock->remove_temporaries(stage.output.string() + suffix);  // of a killed job
  if (const auto* e = std::get_if<Evaluation>(&stage.inputs))
    lock->remove_temporaries_in(e->spec.video_dir);
  run(stage, context);
  return true;
}

bool made(const Stage& stage) {
  if (!fs::exists(stage.output)) return false;
  const bool sidecar = std::holds_alternative<Training>(stage.inputs) ||
                       std::holds_alternative<PosePretraining>(stage.inputs);
  return !sidecar || fs::exists(stage.output.string() + ".json");
}

void verify_output(const Stage& stage) {
  const std::string path = stage.output.string();
  if (const auto* shard = std::get_if<DemoShard>(&stage.inputs)) {
    const int size = data::Dataset::open(path).size();
    if (size != static_cast<int>(shard->jobs.size()))
      throw std::runtime_error("demo shard '" + path + "' holds " + std::to_string(size) +
                               " demos, not " + std::to_string(shard->jobs.size()));
  } else if (std::holds_alternative<DemoMerge>(stage.inputs)) {
    data::Dataset::open(path);
  } else if (std::holds_alternative<PosePretraining>(stage.inputs)) {
    nn::load_pose_encoder(path);
  } else if (std::holds_alternative<Training>(stage.inputs)) {
    load_trained_policy(path);
  } else {
    std::ifstream in(path);
    std::stringstream text;
    text << in.rdbuf();
    result_from_json(text.str(), path);
  }
}

std::string to_spec(const Stage& stage) {
  const json inputs = std::visit([](const auto& x) { return inputs_json(x); }, stage.inputs);
  return json{{"format", kSpecFormat},
              {"kind", stage.kind()},
              {"key", stage.key},
              {"output", stage.output.string()},
              {"inputs", inputs}}
             .dump(1) +
         "\n";
}

Stage stage_from_spec(const std::string& text, const std::string& path) {
  try {
    const json j = json::parse(text);
    if (j.at("format") != kSpecFormat) throw std::runtime_error("not a tessera stage spec");
    Stage s;
    const std::string kind = j.at("kind");
    if (kind == "demos")
      s.inputs = shard_from(j.at("inputs"));
    else if (kind == "merge")
      s.inputs = merge_from(j.at("inputs"));
    else if (kind == "pretrain")
      s.inputs = pretraining_from(j.at("inputs"));
    else if (kind == "train" || kind == "finetune")
      s.inputs = training_from(j.at("inputs"));
    else if (kind == "evaluate")
      s.inputs = evaluation_from(j.at("inputs"), path);
    else
      throw std::runtime_error("unknown stage kind '" + kind + "'");
    s.key = j.at("key");
    s.output = j.at("output").get<std::string>();
    return s;
  } catch (const json::parse_error& e) {
    throw std::runtime_error("stage spec '" + path + "': not JSON (syntax error at byte " +
                             std::to_string(e.byte) + ")");
  } catch (const std::exception& e) {
    throw std::runtime_error("stage spec '" + path + "': " + e.what());
  }
}

void write_spec(const Stage& stage, const fs::path& path) {
  base::write_file_atomic(path.string(), to_spec(stage));
}

Stage read_spec(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("stage spec '" + path.string() + "': cannot read it");
  std::stringstream text;
  text << in.rdbuf();
  return stage_from_spec(text.str(), path.string());
}

}  // namespace tess::experiment
