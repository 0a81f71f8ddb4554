// Datasets in the language: `demos` turns its arguments into the request the demos stages make
// (experiment/demos.hpp); `show` writes a demo's video.
#include "tess/runtime/dataset_value.hpp"

#include <filesystem>
#include <opencv2/imgproc.hpp>

#include "tess/base/fnv1a.hpp"
#include "tess/experiment/demos.hpp"
#include "tess/experiment/stage.hpp"
#include "tess/planner/planner.hpp"
#include "tess/runtime/design_value.hpp"
#include "tess/runtime/task_value.hpp"
#include "tess/sim/mp4_writer.hpp"
#include "tess/sim/renderer.hpp"

namespace tess::runtime {

using lang::CallArgs;
using lang::Interpreter;
using lang::Type;
using lang::Value;
namespace fs = std::filesystem;

namespace {

planner::PlannerSettings planner_arg(const CallArgs& a) {
  planner::PlannerSettings s;
  const Value* v = a.keyword("planner");
  if (!v || v->is_nil()) return s;
  if (v->type() != Type::Record) a.type_error("planner", "a record of planner settings", *v);
  const std::vector<std::string> known = {"knots",  "max_speed",       "max_accel",   "clearance",
                                          "jitter", "approach_height", "max_attempts"};
  for (const auto& field : v->as<lang::RecordObj>()->fields) {
    const std::string& key = field.first;  // not a structured binding: clang 14 cannot capture one
    const Value& value = field.second;
    auto number = [&] {
      if (!value.is_number()) a.type_error("planner." + key, "a number", value);
      return value.as_number();
    };
    if (key == "knots")
      s.knots = static_cast<int>(number());
    else if (key == "max_speed")
      s.max_speed = number();
    else if (key == "max_accel")
      s.max_accel = number();
    else if (key == "clearance")
      s.clearance = number();
    else if (key == "jitter")
      s.jitter = number();
    else if (key == "approach_height")
      s.approach_height = number();
    else if (key == "max_attempts")
      s.max_attempts = static_cast<int>(number());
    else
      throw lang::Error("demos(): planner has no setting '" + key + "'" +
                        lang::suggest(key, known));
  }
  return s;
}

experiment::DemosRequest demos_request(Interpreter& in, const CallArgs& a) {
  const TaskValue& t = task_arg(a, 0);
  const design::Design& d = design_arg(a, 1, "D");
  design::check_same_space(design::Design{t.space, {}, {}}, d, "demos(T, D)");
  int64_t per_tuple = a.get_int(CallArgs::keyword_only, "per_tuple", 10);
  if (per_tuple < 1 || per_tuple > 100000)
    throw lang::Error("demos(): per_tuple must be 1 to 100000");
  if (d.rows.empty()) throw lang::Error("demos(): the design has no tuples");
  uint64_t seed = seed_of(in, a);
  experiment::DemosRequest r;
  experiment::DemosFacts& f = r.facts;
  f.task = t.name;
  for (const auto& factor : t.space->factors) r.factors.push_back(factor.name);
  f.scene = t.scene;
  f.planner = planner_arg(a);
  f.episode.horizon = horizon_arg(a);
  f.episode.render = a.get_bool(CallArgs::keyword_only, "images", true);
  f.vocab = t.vocab(in).slots;
  for (size_t i = 0; i < d.rows.size(); ++i) {
    experiment::DemoJob job;
    for (size_t k = 0; k < d.rows[i].size(); ++k)
      job.tuple.push_back(t.space->factors[k].levels[d.rows[i][k]].name);
    job.instruction = t.instruction_names(in, d.rows[i], "demos");
    job.stages = t.stages(in, d.rows[i], "demos");
    f.instructions[experiment::tuple_key(job.tuple)] = job.instruction;
    // Seeds follow the tuple, not its row in D: a tuple's demos are the same in every design.
    uint64_t tuple_code = 0;
    for (size_t k = 0; k < d.rows[i].size(); ++k)
      tuple_code =
          tuple_code * t.space->factors[k].levels.size() + static_cast<uint64_t>(d.rows[i][k]);
    for (int64_t k = 0; k < per_tuple; ++k) {
      job.seed = experiment::derive_seed(seed, {tuple_code, static_cast<uint64_t>(k)});
      r.jobs.push_back(job);
    }
  }
  return r;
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
    cv::resize(both, scaled, cv::Size(), scale, scale,
               cv::INTER_NEAREST);  // RGB still: the writer converts
    big.data.assign(scaled.data, scaled.data + scaled.total() * 3);
    video->add(big);
  }
  video->finish();
}

// FNV-1a over a demo's actions, states and low-dimensional observations: equal demos, equal text.
std::string demo_checksum(const data::DemoRecord& d) {
  base::Fnv1a h;
  h.add(d.actions.data(), d.actions.size() * sizeof(float));
  for (const auto* v :
       {&d.states, &d.robot0_eef_pos, &d.robot0_eef_quat, &d.robot0_gripper_qpos, &d.object})
    h.add(v->data(), v->size() * sizeof(double));
  return h.hex();
}

}  // namespace

std::string DatasetValue::repr() const {
  return data ? data->summary() : "dataset (being made: " + promised_path_ + ")";
}

std::vector<std::string> DatasetValue::field_names() const {
  return {"path", "demos", "steps", "tuples", "planner_success", "key", "env_args"};
}

bool DatasetValue::get_field(const std::string& name, Value& out) const {
  if (!data) return false;
  if (name == "path")
    out = lang::make_string(data->path());
  else if (name == "demos")
    out = Value::integer(data->size());
  else if (name == "steps")
    out = Value::integer(data->total_steps());
  else if (name == "planner_success")
    out = Value::number(data->planner_success_rate());
  else if (name == "key")
    out = lang::make_string(data->info().key);
  else if (name == "env_args")
    out = lang::make_string(data->info().env_args);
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
  if (!data) return false;
  out = data->size();
  return true;
}

bool DatasetValue::index(Interpreter&, const Value& key, Value& out) const {
  if (!data) return false;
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
  return lang::make_native<DatasetValue>(guarded(
      "load", [&] { return std::make_shared<const data::Dataset>(data::Dataset::open(path)); }));
}

void define_dataset_builtins(Interpreter& in, const std::shared_ptr<StageCalls>& calls) {
  define_stage_builtin(
      in, calls, "experiments",
      "demos(T, D, per_tuple: 10, seed: nil, images: true, horizon: 500, planner: nil)",
      "Ipopt-planned demonstrations of every tuple of D, per_tuple each, as a robomimic HDF5 "
      "dataset "
      "(cached: the same call reuses the file).",
      [](Interpreter& in, CallArgs& a) {
        a.expect_count(2, 2);
        experiment::DemosRequest r = demos_request(in, a);
        return lang::make_native<DatasetValue>(guarded("demos", [&] {
          const std::filesystem::path path = experiment::make_demos(stage_context(in), r);
          return std::make_shared<const data::Dataset>(data::Dataset::open(path.string()));
        }));
      },
      {.promise = [](const experiment::Stage& merge, const CallArgs&) {
        return lang::make_native<DatasetValue>(merge.output.string(),
                                               std::get<experiment::DemoMerge>(merge.inputs).info);
      }});
  in.define(
      "experiments", "show(data, i, path: nil)",
      "Writes demo i of a dataset as an MP4 (both cameras side by side); returns the path.",
      [](Interpreter& in, CallArgs& a) {
        a.expect_count(2, 2);
        const DatasetValue& d = dataset_arg(a, 0, "data");
        int64_t i = a.get_int(1, "i");
        if (i < 0 || i >= d.data->size())
          throw lang::Error("show(): demo " + std::to_string(i) + " out of range (" +
                            std::to_string(d.data->size()) + " demos)");
        std::string path = a.get_string(CallArgs::keyword_only, "path", "");
        if (path.empty())
          path = (fs::path(in.options().out_dir) / ("demo_" + std::to_string(i) + ".mp4")).string();
        fs::create_directories(fs::absolute(path).parent_path());
        guarded("show", [&] {
          write_demo_video(d.data->read(static_cast<int>(i), true), path);
          return 0;
        });
        return lang::make_string(path);
      });
}

}  // namespace tess::runtime
