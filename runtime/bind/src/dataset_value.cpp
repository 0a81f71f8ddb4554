// Datasets in the language: `demos` plans and records demonstrations of a design's tuples in
// worker processes and caches the HDF5 file; `show` writes a demo's video.
#include "tess/runtime/dataset_value.hpp"

#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "tess/experiment/progress.hpp"
#include "tess/experiment/workers.hpp"
#include "tess/planner/planner.hpp"
#include "tess/runtime/cache.hpp"
#include "tess/runtime/cache_lock.hpp"
#include "tess/runtime/design_value.hpp"
#include "tess/runtime/task_value.hpp"
#include "tess/sim/mp4_writer.hpp"
#include "tess/sim/renderer.hpp"

namespace tess::runtime {

using lang::CallArgs;
using lang::Interpreter;
using lang::Type;
using lang::Value;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

constexpr int kShardDemos = 8;  // demos per worker shard: the unit of resuming an interrupted run

// One demo to plan: tuple i of the design, its k-th demonstration.
struct DemoJob {
  std::vector<std::string> tuple;
  std::vector<std::string> instruction;
  sim::Task stages;
  std::uint64_t seed = 0;
};

struct DemosRequest {
  std::string task;
  std::vector<std::string> factors;
  sim::SceneSpec scene;
  planner::PlannerSettings settings;
  sim::EpisodeOptions episode;
  std::vector<DemoJob> jobs;
  json instruction_vocab;
};

json scene_json(const sim::SceneSpec& s) {
  json objects = json::array(), receptacles = json::array(), buttons = json::array();
  for (const auto& o : s.objects) objects.push_back(o.name);
  for (const auto& r : s.receptacles) receptacles.push_back(r.name);
  for (const auto& b : s.buttons) buttons.push_back(b.name);
  return {{"objects", objects}, {"receptacles", receptacles}, {"buttons", buttons}, {"table_half", s.table_half},
          {"max_yaw", s.max_yaw}, {"sleep", s.sleep}};
}

// robomimic's env_args: what environment, with which settings, the demos come from.
json env_args(const DemosRequest& r) {
  return {{"env_name", r.task},
          {"type", "tessera"},
          {"env_kwargs",
           {{"scene", scene_json(r.scene)},
            {"controller", "OSC_POSE"},
            {"control_freq", 20},
            {"horizon", r.episode.horizon},
            {"camera_names", r.episode.render ? json{"agentview", "robot0_eye_in_hand"} : json::array()},
            {"camera_height", r.scene.camera.height},
            {"camera_width", r.scene.camera.width},
            {"planner", planner::describe(r.settings)}}}};
}

data::DemoRecord record_of(const DemosRequest& r, const DemoJob& job, const planner::PlannedDemo& demo) {
  const planner::Recording& rec = demo.recording;
  data::DemoRecord d;
  d.task = r.task;
  d.factors = r.factors;
  d.tuple = job.tuple;
  d.seed = demo.seed;
  d.attempts = demo.attempts;
  d.steps = static_cast<int>(rec.actions.size());
  for (int t = 0; t < d.steps; ++t) {
    const sim::Observation& o = rec.observations[t];
    for (double x : rec.actions[t]) d.actions.push_back(static_cast<float>(x));
    d.rewards.push_back(t == d.steps - 1 && rec.outcome.success ? 1.0 : 0.0);
    d.dones.push_back(t == d.steps - 1 ? 1 : 0);
    d.states.insert(d.states.end(), rec.states[t].begin(), rec.states[t].end());
    d.robot0_eef_pos.insert(d.robot0_eef_pos.end(), o.robot0_eef_pos.begin(), o.robot0_eef_pos.end());
    d.robot0_eef_quat.insert(d.robot0_eef_quat.end(), o.robot0_eef_quat.begin(), o.robot0_eef_quat.end());
    d.robot0_gripper_qpos.insert(d.robot0_gripper_qpos.end(), o.robot0_gripper_qpos.begin(),
                                 o.robot0_gripper_qpos.end());
    d.object.insert(d.object.end(), o.object.begin(), o.object.end());
    if (!o.agentview_image.empty()) {
      d.image_height = o.agentview_image.height;
      d.image_width = o.agentview_image.width;
      d.agentview_image.insert(d.agentview_image.end(), o.agentview_image.data.begin(), o.agentview_image.data.end());
      d.robot0_eye_in_hand_image.insert(d.robot0_eye_in_hand_image.end(), o.robot0_eye_in_hand_image.data.begin(),
                                        o.robot0_eye_in_hand_image.data.end());
    }
  }
  return d;
}

// Plans the demos [first, last) into one shard file.
void make_shard(const DemosRequest& r, const data::DatasetInfo& info, int first, int last,
                       const fs::path& path) {
  std::unique_ptr<sim::Renderer> renderer;
  if (r.episode.render) renderer = std::make_unique<sim::Renderer>(r.scene.camera.width, r.scene.camera.height);
  data::DatasetWriter writer(path.string(), info);
  for (int j = first; j < last; ++j) {
    const DemoJob& job = r.jobs[j];
    planner::PlannedDemo demo = planner::plan_demo(r.scene, job.stages, job.seed, r.settings, r.episode, renderer.get());
    writer.add(record_of(r, job, demo));
  }
  writer.finish();
}

planner::PlannerSettings planner_arg(const CallArgs& a) {
  planner::PlannerSettings s;
  const Value* v = a.keyword("planner");
  if (!v || v->is_nil()) return s;
  if (v->type() != Type::Record) a.type_error("planner", "a record of planner settings", *v);
  const std::vector<std::string> known = {"knots", "max_speed", "max_accel", "clearance", "jitter",
                                          "approach_height", "max_attempts"};
  for (const auto& field : v->as<lang::RecordObj>()->fields) {
    const std::string& key = field.first;  // not a structured binding: clang 14 cannot capture one
    const Value& value = field.second;
    auto number = [&] {
      if (!value.is_number()) a.type_error("planner." + key, "a number", value);
      return value.as_number();
    };
    if (key == "knots") s.knots = static_cast<int>(number());
    else if (key == "max_speed") s.max_speed = number();
    else if (key == "max_accel") s.max_accel = number();
    else if (key == "clearance") s.clearance = number();
    else if (key == "jitter") s.jitter = number();
    else if (key == "approach_height") s.approach_height = number();
    else if (key == "max_attempts") s.max_attempts = static_cast<int>(number());
    else throw lang::Error("demos(): planner has no setting '" + key + "'" + lang::suggest(key, known));
  }
  return s;
}

DemosRequest demos_request(Interpreter& in, const CallArgs& a) {
  const TaskValue& t = task_arg(a, 0);
  const design::Design& d = design_arg(a, 1, "D");
  design::check_same_space(design::Design{t.space, {}, {}}, d, "demos(T, D)");
  int64_t per_tuple = a.get_int(CallArgs::keyword_only, "per_tuple", 10);
  if (per_tuple < 1 || per_tuple > 100000) throw lang::Error("demos(): per_tuple must be 1 to 100000");
  if (d.rows.empty()) throw lang::Error("demos(): the design has no tuples");
  uint64_t seed = seed_of(in, a);
  DemosRequest r;
  r.task = t.name;
  for (const auto& f : t.space->factors) r.factors.push_back(f.name);
  r.scene = t.scene;
  r.settings = planner_arg(a);
  r.episode.horizon = static_cast<int>(a.get_int(CallArgs::keyword_only, "horizon", 500));
  if (r.episode.horizon < 1 || r.episode.horizon > 100000) throw lang::Error("demos(): horizon must be 1 to 100000");
  r.episode.render = a.get_bool(CallArgs::keyword_only, "images", true);
  r.instruction_vocab = t.vocab(in).slots;
  for (size_t i = 0; i < d.rows.size(); ++i) {
    DemoJob job;
    for (size_t f = 0; f < d.rows[i].size(); ++f) job.tuple.push_back(t.space->factors[f].levels[d.rows[i][f]].name);
    job.instruction = t.instruction_names(in, d.rows[i], "demos");
    job.stages = t.stages(in, d.rows[i], "demos");
    // Seeds follow the tuple, not its row in D: a tuple's demos are the same in every design.
    uint64_t tuple_code = 0;
    for (size_t f = 0; f < d.rows[i].size(); ++f)
      tuple_code = tuple_code * t.space->factors[f].levels.size() + static_cast<uint64_t>(d.rows[i][f]);
    for (int64_t k = 0; k < per_tuple; ++k) {
      job.seed = derive_seed(seed, {tuple_code, static_cast<uint64_t>(k)});
      r.jobs.push_back(job);
    }
  }
  return r;
}

// Everything that determines the file: the key it is cached under.
std::string describe(const DemosRequest& r) {
  json j = env_args(r);
  json jobs = json::array();
  for (const DemoJob& job : r.jobs) {
    json stages = json::array();
    for (const sim::Stage& s : job.stages) stages.push_back(sim::describe(s));
    jobs.push_back({job.tuple, job.instruction, job.seed, stages});
  }
  j["jobs"] = jobs;
  j["factors"] = r.factors;
  return j.dump();
}

std::shared_ptr<const data::Dataset> make_demos(Interpreter& in, const DemosRequest& r) {
  const std::string key = cache_key(describe(r));
  const fs::path path = cache_dir(in) / ("demos-" + r.task + "-" + key + ".hdf5");
  const StageTimer timer(in, "demos", path);
  // Another run making the same file is waited for; then its file is used.
  const auto lock = lock_unless_made(path, "demos", [&] { return fs::exists(path); });
  if (!lock) {
    auto cached = std::make_shared<const data::Dataset>(data::Dataset::open(path.string()));
    timer.cached();
    return cached;
  }
  lock->remove_temporaries(path);  // left by a run killed while merging

  data::DatasetInfo info;
  info.env_args = env_args(r).dump();
  info.key = key;
  info.attributes["instruction_vocab"] = r.instruction_vocab.dump();
  json instructions = json::object();
  for (const DemoJob& job : r.jobs) {
    std::string tuple_key;
    for (const auto& n : job.tuple) tuple_key += (tuple_key.empty() ? "" : "|") + n;
    instructions[tuple_key] = job.instruction;
  }
  info.attributes["instructions"] = instructions.dump();
  info.attributes["planner"] = planner::describe(r.settings);

  // Shards already on disk from an interrupted run are complete (written atomically): keep them.
  const fs::path parts = cache_dir(in) / ("demos-" + r.task + "-" + key + ".parts");
  fs::create_directories(parts);
  lock->remove_temporaries_in(parts);  // of a killed worker
  const int n = static_cast<int>(r.jobs.size());
  const int shards = (n + kShardDemos - 1) / kShardDemos;
  std::vector<std::string> shard_paths;
  std::vector<int> missing;
  for (int s = 0; s < shards; ++s) {
    shard_paths.push_back((parts / ("shard-" + std::to_string(s) + ".hdf5")).string());
    bool usable = false;
    if (fs::exists(shard_paths.back())) {
      try {
        usable = data::Dataset::open(shard_paths.back()).size() == std::min(kShardDemos, n - s * kShardDemos);
      } catch (const data::DataError&) {
      }
    }
    if (!usable) missing.push_back(s);
  }
  experiment::Progress progress("demos " + r.task, n, "demos");
  const int already = n - [&] {
    int m = 0;
    for (int s : missing) m += std::min(kShardDemos, n - s * kShardDemos);
    return m;
  }();
  if (already > 0)
    std::fprintf(stderr, "demos %s: %d of %d demos found from an interrupted run\n", r.task.c_str(), already, n);
  progress.update(already);
  experiment::parallel_map(
      jobs_of(in), static_cast<int>(missing.size()),
      [&](int item) {
        const int s = missing[item];
        make_shard(r, info, s * kShardDemos, std::min(n, (s + 1) * kShardDemos), shard_paths[s]);
        return std::string();
      },
      [&](int done) { progress.update(std::min(n, already + done * kShardDemos)); });
  progress.finish();

  info.attempts = 0;  // merge sums the shards' own counts
  data::merge(shard_paths, path.string(), info);
  fs::remove_all(parts);
  auto made = std::make_shared<const data::Dataset>(data::Dataset::open(path.string()));
  timer.made(n - already, "demos");
  return made;
}

// Demo i's frames as an MP4: agentview and eye-in-hand side by side, scaled up for viewing.
void write_demo_video(const data::DemoRecord& d, const std::string& path) {
  if (d.image_height == 0) throw lang::Error("show(): the dataset was made with images: false");
  const int h = d.image_height, w = d.image_width, scale = std::max(1, 256 / h);
  std::unique_ptr<sim::Mp4Writer> video;
  try {
    video = std::make_unique<sim::Mp4Writer>(path, 2 * w * scale, h * scale);
  } catch (const std::runtime_error&) {
    throw lang::Error("show(): cannot write a video at '" + path + "'");
  }
  const size_t frame = static_cast<size_t>(h) * w * 3;
  sim::Image big;
  big.height = h * scale;
  big.width = 2 * w * scale;
  for (int t = 0; t < d.steps; ++t) {
    cv::Mat a(h, w, CV_8UC3, const_cast<uint8_t*>(d.agentview_image.data() + t * frame));
    cv::Mat b(h, w, CV_8UC3, const_cast<uint8_t*>(d.robot0_eye_in_hand_image.data() + t * frame));
    cv::Mat both, scaled;
    cv::hconcat(a, b, both);
    cv::resize(both, scaled, cv::Size(), scale, scale, cv::INTER_NEAREST);  // RGB still: the writer converts
    big.data.assign(scaled.data, scaled.data + scaled.total() * 3);
    video->add(big);
  }
  video->finish();
}

// FNV-1a over a demo's actions, states and low-dimensional observations: equal demos, equal text.
std::string demo_checksum(const data::DemoRecord& d) {
  base::Fnv1a h;
  h.add(d.actions.data(), d.actions.size() * sizeof(float));
  for (const auto* v : {&d.states, &d.robot0_eef_pos, &d.robot0_eef_quat, &d.robot0_gripper_qpos, &d.object})
    h.add(v->data(), v->size() * sizeof(double));
  return h.hex();
}

}  // namespace

std::string DatasetValue::repr() const { return data->summary(); }

std::vector<std::string> DatasetValue::field_names() const {
  return {"path", "demos", "steps", "tuples", "planner_success", "key", "env_args"};
}

bool DatasetValue::get_field(const std::string& name, Value& out) const {
  if (name == "path") out = lang::make_string(data->path());
  else if (name == "demos") out = Value::integer(data->size());
  else if (name == "steps") out = Value::integer(data->total_steps());
  else if (name == "planner_success") out = Value::number(data->planner_success_rate());
  else if (name == "key") out = lang::make_string(data->info().key);
  else if (name == "env_args") out = lang::make_string(data->info().env_args);
  else if (name == "tuples") {
    std::vector<Value> rows;
    for (const data::TupleCount& c : data->per_tuple()) {
      Value rec = lang::make_record();
      rec.as<lang::RecordObj>()->set("tuple", string_list(c.tuple));
      rec.as<lang::RecordObj>()->set("demos", Value::integer(c.demos));
      rec.as<lang::RecordObj>()->set("steps", Value::integer(c.steps));
      rows.push_back(rec);
    }
    out = lang::make_list(std::move(rows));
  } else {
    return false;
  }
  return true;
}

bool DatasetValue::length(int64_t& out) const {
  out = data->size();
  return true;
}

bool DatasetValue::index(Interpreter&, const Value& key, Value& out) const {
  if (!key.is_int()) return false;
  int64_t i = key.as_int();
  if (i < 0) i += data->size();
  if (i < 0 || i >= data->size())
    throw lang::Error("dataset index " + std::to_string(key.as_int()) + " out of range (" +
                      std::to_string(data->size()) + " demos)");
  data::DemoRecord d = guarded("dataset", [&] { return data->read(static_cast<int>(i), false); });
  Value rec = lang::make_record();
  auto* r = rec.as<lang::RecordObj>();
  r->set("task", lang::make_string(d.task));
  r->set("tuple", string_list(d.tuple));
  r->set("seed", Value::integer(static_cast<int64_t>(d.seed)));
  r->set("steps", Value::integer(d.steps));
  r->set("attempts", Value::integer(d.attempts));
  r->set("checksum", lang::make_string(demo_checksum(d)));
  out = rec;
  return true;
}

const DatasetValue& dataset_arg(const CallArgs& a, size_t i, std::string_view name) {
  const Value& v = a.get(i, name);
  if (v.type() == Type::Native)
    if (auto* d = dynamic_cast<DatasetValue*>(v.as<lang::NativeObject>())) return *d;
  a.type_error(name, "a dataset", v);
}

Value open_dataset(const std::string& path) {
  return lang::make_native<DatasetValue>(guarded("load", [&] {
    return std::make_shared<const data::Dataset>(data::Dataset::open(path));
  }));
}

void define_dataset_builtins(Interpreter& in) {
  in.define("experiments", "demos(T, D, per_tuple: 10, seed: nil, images: true, horizon: 500, planner: nil)",
            "Ipopt-planned demonstrations of every tuple of D, per_tuple each, as a robomimic HDF5 dataset "
            "(cached: the same call reuses the file).",
            [](Interpreter& in, CallArgs& a) {
              a.expect_count(2, 2);
              DemosRequest r = demos_request(in, a);
              return lang::make_native<DatasetValue>(guarded("demos", [&] { return make_demos(in, r); }));
            });
  in.define("experiments", "show(data, i, path: nil)",
            "Writes demo i of a dataset as an MP4 (both cameras side by side); returns the path.",
            [](Interpreter& in, CallArgs& a) {
              a.expect_count(2, 2);
              const DatasetValue& d = dataset_arg(a, 0, "data");
              int64_t i = a.get_int(1, "i");
              if (i < 0 || i >= d.data->size())
                throw lang::Error("show(): demo " + std::to_string(i) + " out of range (" +
                                  std::to_string(d.data->size()) + " demos)");
              std::string path = a.get_string(CallArgs::keyword_only, "path", "");
              if (path.empty()) path = (fs::path(in.options().out_dir) / ("demo_" + std::to_string(i) + ".mp4")).string();
              fs::create_directories(fs::absolute(path).parent_path());
              guarded("show", [&] {
                write_demo_video(d.data->read(static_cast<int>(i), true), path);
                return 0;
              });
              return lang::make_string(path);
            });
}

}  // namespace tess::runtime
