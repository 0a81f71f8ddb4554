// JSON twins of the plain values in stage spec files.
#include "spec_json.hpp"

#include <stdexcept>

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
    case sim::StageKind::pick: return "pick";
    case sim::StageKind::place: return "place";
    case sim::StageKind::press: return "press";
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
    out.push_back({{"kind", kind_name(s.kind)}, {"object", s.object}, {"receptacle", s.receptacle}, {"button", s.button}});
  return out;
}

sim::Task task(const json& j) {
  sim::Task out;
  for (const json& s : j) {
    const std::string kind = s.at("kind").get<std::string>();
    if (kind == "pick") out.push_back(sim::pick(s.at("object").get<std::string>()));
    else if (kind == "place") out.push_back(sim::place(s.at("object").get<std::string>(), s.at("receptacle").get<std::string>()));
    else if (kind == "press") out.push_back(sim::press(s.at("button").get<std::string>()));
    else throw std::invalid_argument("stage kind '" + kind + "' is not pick, place or press");
  }
  return out;
}

json planner(const planner::PlannerSettings& s) {
  return {{"knots", s.knots},         {"max_speed", s.max_speed},     {"max_accel", s.max_accel},
          {"clearance", s.clearance}, {"jitter", s.jitter},           {"approach_height", s.approach_height},
          {"max_yaw_rate", s.max_yaw_rate}, {"max_attempts", s.max_attempts}, {"derivative_test", s.derivative_test},
          {"noise", s.noise},         {"noise_corr", s.noise_corr}};
}

planner::PlannerSettings planner(const json& j) {
  planner::PlannerSettings s;
  s.knots = j.at("knots");
  s.max_speed = j.at("max_speed");
  s.max_accel = j.at("max_accel");
  s.clearance = j.at("clearance");
  s.jitter = j.at("jitter");
  s.approach_height = j.at("approach_height");
  s.max_yaw_rate = j.at("max_yaw_rate");
  s.max_attempts = j.at("max_attempts");
  s.derivative_test = j.at("derivative_test");
  s.noise = j.at("noise");
  s.noise_corr = j.at("noise_corr");
  return s;
}

json episode(const sim::EpisodeOptions& o) {
  return {{"horizon", o.horizon}, {"render", o.render}, {"stop_on_success", o.stop_on_success}};
}

sim::EpisodeOptions episode(const json& j) {
  sim::EpisodeOptions o;
  o.horizon = j.at("horizon");
  o.render = j.at("render");
  o.stop_on_success = j.at("stop_on_success");
  return o;
}

json info(const data::DatasetInfo& i) {
  return {{"env_args", i.env_args}, {"key", i.key}, {"attributes", i.attributes}, {"attempts", i.attempts}};
}

data::DatasetInfo info(const json& j) {
  data::DatasetInfo i;
  i.env_args = j.at("env_args");
  i.key = j.at("key");
  i.attributes = j.at("attributes").get<std::map<std::string, std::string>>();
  i.attempts = j.at("attempts");
  return i;
}

json agent(const AgentOptions& a) {
  return {{"execute", a.execute},
          {"sample", {{"steps", a.sample.steps}, {"heun", a.sample.heun}, {"use_ema", a.sample.use_ema},
                      {"threads", a.sample.threads}}},
          {"ensemble", a.ensemble}};
}

AgentOptions agent(const json& j) {
  AgentOptions a;
  a.execute = j.at("execute");
  const json& s = j.at("sample");
  a.sample.steps = s.at("steps");
  a.sample.heun = s.at("heun");
  a.sample.use_ema = s.at("use_ema");
  a.sample.threads = s.at("threads");
  a.ensemble = j.at("ensemble");
  return a;
}

json config(const nn::PolicyConfig& c) {
  return {{"obs_tokens", c.obs_tokens}, {"obs_dim", c.obs_dim},   {"levels", c.levels},
          {"proprio_dim", c.proprio_dim}, {"action_dim", c.action_dim}, {"chunk", c.chunk},
          {"width", c.width},           {"heads", c.heads},       {"qformer_layers", c.qformer_layers},
          {"head_layers", c.head_layers}, {"mlp_ratio", c.mlp_ratio}, {"relative_positions", c.relative_positions}};
}

nn::PolicyConfig config(const json& j) {
  nn::PolicyConfig c;
  c.obs_tokens = j.at("obs_tokens");
  c.obs_dim = j.at("obs_dim");
  c.levels = j.at("levels").get<std::vector<int>>();
  c.proprio_dim = j.at("proprio_dim");
  c.action_dim = j.at("action_dim");
  c.chunk = j.at("chunk");
  c.width = j.at("width");
  c.heads = j.at("heads");
  c.qformer_layers = j.at("qformer_layers");
  c.head_layers = j.at("head_layers");
  c.mlp_ratio = j.at("mlp_ratio");
  c.relative_positions = j.at("relative_positions");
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
          {"identity_init", o.identity_init},
          {"freeze", o.freeze},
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
  o.adamw = {a.at(0).get<double>(), a.at(1).get<double>(), a.at(2).get<double>(), a.at(3).get<double>()};
  const std::string time = j.at("time");
  if (time != "uniform" && time != "beta") throw std::invalid_argument("time must be \"uniform\" or \"beta\"");
  o.time = time == "beta" ? nn::TimeSampling::Beta : nn::TimeSampling::Uniform;
  o.seed = j.at("seed").get<std::uint64_t>();
  o.threads = j.at("threads");
  o.start_steps = j.at("start_steps");
  o.start_repeat = j.at("start_repeat");
  o.identity_init = j.at("identity_init");
  o.freeze = j.at("freeze").get<std::vector<std::string>>();
  o.checkpoint_every = j.at("checkpoint_every");
  return o;
}

json tuple(const EvalTuple& t) {
  return {{"levels", t.levels}, {"task", task(t.task)}, {"instruction", t.instruction}, {"in_train", t.in_train}};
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
