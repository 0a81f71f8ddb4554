// JSON twins of the plain values in stage spec files.
#include "spec_json.hpp"

#include <stdexcept>

// Field-by-field JSON of the plain structs; from_json reads every field with at(), so a
// missing one is an error. (The video path is not a stage's input: demos write no videos.)
namespace tess::planner {
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(PlannerSettings, knots, max_speed, max_accel, clearance, jitter,
                                   approach_height, max_yaw_rate, max_attempts, derivative_test,
                                   noise, noise_corr)
}
namespace tess::sim {
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(EpisodeOptions, horizon, render, stop_on_success)
}
namespace tess::data {
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(DatasetInfo, env_args, key, attributes, attempts)
}
namespace tess::nn {
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(SampleOptions, steps, heun, use_ema, threads, guidance)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(PolicyConfig, obs_tokens, obs_dim, levels, proprio_dim,
                                   action_dim, chunk, width, heads, qformer_layers, head_layers,
                                   mlp_ratio, relative_positions)
}  // namespace tess::nn
namespace tess::experiment {
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(AgentOptions, execute, sample, ensemble, obs_noise, obs_jitter)
}

namespace tess::experiment::spec {

namespace {

template <class Specs>
std::vector<std::string> names(const Specs& xs) {
  std::vector<std::string> out;
  for (const auto& x : xs) out.push_back(x.name);
  return out;
}

const char* kind_name(sim::StageKind k) {
  switch (k) {
    case sim::StageKind::pick:
      return "pick";
    case sim::StageKind::place:
      return "place";
    case sim::StageKind::press:
      return "press";
  }
  return "?";
}

}  // namespace

json scene(const sim::SceneSpec& s) {
  return {{"objects", names(s.objects)},
          {"receptacles", names(s.receptacles)},
          {"buttons", names(s.buttons)},
          {"table_half", s.table_half},
          {"max_yaw", s.max_yaw},
          {"sleep", s.sleep},
          {"camera", {s.camera.width, s.camera.height}},
          {"video", {s.video.width, s.video.height}}};
}

sim::SceneSpec scene(const json& j) {
  sim::SceneSpec s = sim::select_scene(j.at("objects").get<std::vector<std::string>>(),
                                       j.at("receptacles").get<std::vector<std::string>>(),
                                       j.at("buttons").get<std::vector<std::string>>());
  s.table_half = j.at("table_half").get<double>();
  s.max_yaw = j.at("max_yaw").get<double>();
  s.sleep = j.at("sleep").get<bool>();
  s.camera = {j.at("camera").at(0).get<int>(), j.at("camera").at(1).get<int>()};
  s.video = {j.at("video").at(0).get<int>(), j.at("video").at(1).get<int>()};
  sim::validate(s);
  return s;
}

json task(const sim::Task& t) {
  json out = json::array();
  for (const sim::Stage& s : t)
    out.push_back({{"kind", kind_name(s.kind)},
                   {"object", s.object},
                   {"receptacle", s.receptacle},
                   {"button", s.button}});
  return out;
}

sim::Task task(const json& j) {
  sim::Task out;
  for (const json& s : j) {
    const std::string kind = s.at("kind").get<std::string>();
    if (kind == "pick")
      out.push_back(sim::pick(s.at("object").get<std::string>()));
    else if (kind == "place")
      out.push_back(
          sim::place(s.at("object").get<std::string>(), s.at("receptacle").get<std::string>()));
    else if (kind == "press")
      out.push_back(sim::press(s.at("button").get<std::string>()));
    else
      throw std::invalid_argument("stage kind '" + kind + "' is not pick, place or press");
  }
  return out;
}

json planner(const planner::PlannerSettings& s) { return s; }
planner::PlannerSettings planner(const json& j) { return j.get<planner::PlannerSettings>(); }

json episode(const sim::EpisodeOptions& o) { return o; }
sim::EpisodeOptions episode(const json& j) { return j.get<sim::EpisodeOptions>(); }

json info(const data::DatasetInfo& i) { return i; }
data::DatasetInfo info(const json& j) { return j.get<data::DatasetInfo>(); }

json agent(const AgentOptions& a) { return a; }
AgentOptions agent(const json& j) { return j.get<AgentOptions>(); }

json config(const nn::PolicyConfig& c) { return c; }

nn::PolicyConfig config(const json& j) {
  auto c = j.get<nn::PolicyConfig>();
  c.validate();
  return c;
}

json options(const nn::TrainOptions& o) {
  return {{"steps", o.steps},
          {"batch", o.batch},
          {"lr", o.lr},
          {"min_lr", o.min_lr},
          {"warmup", o.warmup},
          {"clip", o.clip},
          {"ema", o.ema},
          {"adamw", {o.adamw.beta1, o.adamw.beta2, o.adamw.eps, o.adamw.weight_decay}},
          {"time", o.time == nn::TimeSampling::Beta ? "beta" : "uniform"},
          {"seed", o.seed},
          {"threads", o.threads},
          {"start_steps", o.start_steps},
          {"start_repeat", o.start_repeat},
          {"start_grasps", o.start_grasps},
          {"starts_first", o.starts_first},
          {"identity_init", o.identity_init},
          {"freeze", o.freeze},
          {"encoder_lr", o.encoder_lr},
          {"encoder_shift", o.encoder_shift},
          {"obs_noise", o.obs_noise},
          {"checkpoint_every", o.checkpoint_every}};
}

nn::TrainOptions options(const json& j) {
  nn::TrainOptions o;
  o.steps = j.at("steps");
  o.batch = j.at("batch");
  o.lr = j.at("lr");
  o.min_lr = j.at("min_lr");
  o.warmup = j.at("warmup");
  o.clip = j.at("clip");
  o.ema = j.at("ema");
  const json& a = j.at("adamw");
  o.adamw = {a.at(0).get<double>(), a.at(1).get<double>(), a.at(2).get<double>(),
             a.at(3).get<double>()};
  const std::string time = j.at("time");
  if (time != "uniform" && time != "beta")
    throw std::invalid_argument("time must be \"uniform\" or \"beta\"");
  o.time = time == "beta" ? nn::TimeSampling::Beta : nn::TimeSampling::Uniform;
  o.seed = j.at("seed").get<std::uint64_t>();
  o.threads = j.at("threads");
  o.start_steps = j.at("start_steps");
  o.start_repeat = j.at("start_repeat");
  o.start_grasps = j.at("start_grasps");
  o.starts_first = j.at("starts_first");
  o.identity_init = j.at("identity_init");
  o.freeze = j.at("freeze").get<std::vector<std::string>>();
  o.encoder_lr = j.at("encoder_lr");
  o.encoder_shift = j.at("encoder_shift");
  o.obs_noise = j.at("obs_noise");
  o.checkpoint_every = j.at("checkpoint_every");
  return o;
}

json tuple(const EvalTuple& t) {
  return {{"levels", t.levels},
          {"task", task(t.task)},
          {"instruction", t.instruction},
          {"in_train", t.in_train}};
}

EvalTuple tuple(const json& j) {
  EvalTuple t;
  t.levels = j.at("levels").get<std::vector<std::string>>();
  t.task = task(j.at("task"));
  t.instruction = j.at("instruction").get<std::vector<int>>();
  t.in_train = j.at("in_train");
  return t;
}

}  // namespace tess::experiment::spec
