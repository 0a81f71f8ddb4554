// train_policy and finetune in the language: a dataset's demos become the network's tokens
// (frame features computed once per dataset by the frozen encoder), training shows a progress
// line, and the trained policy is cached under a key of everything that made it; a run killed
// part way resumes from its last training checkpoint beside the cache file.
#include "tess/runtime/policy_value.hpp"

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "tess/design/output.hpp"
#include "tess/experiment/evaluate.hpp"
#include "tess/experiment/progress.hpp"
#include "tess/nn/checkpoint.hpp"
#include "tess/nn/observation.hpp"
#include "tess/nn/train.hpp"
#include "tess/runtime/cache.hpp"
#include "tess/runtime/cache_lock.hpp"
#include "tess/runtime/dataset_value.hpp"
#include "tess/runtime/pose_pretraining.hpp"
#include "tess/runtime/task_value.hpp"

namespace tess::runtime {

using lang::CallArgs;
using lang::Interpreter;
using lang::Type;
using lang::Value;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

// The instruction vocabulary and each tuple's instruction, as `demos` stored them.
struct Instructions {
  std::vector<std::vector<std::string>> vocab;
  std::map<std::string, std::vector<std::string>> of_tuple;  // "cube|mug|red" -> names
};

Instructions instructions_of(const data::Dataset& d) {
  const auto& attrs = d.info().attributes;
  auto vocab = attrs.find("instruction_vocab"), table = attrs.find("instructions");
  if (vocab == attrs.end() || table == attrs.end())
    throw data::DataError(d.path() + ": data: no instruction attributes (not made by demos())");
  Instructions out;
  try {
    out.vocab = json::parse(vocab->second).get<std::vector<std::vector<std::string>>>();
    out.of_tuple = json::parse(table->second).get<std::map<std::string, std::vector<std::string>>>();
  } catch (const json::exception& e) {
    throw data::DataError(d.path() + ": data: malformed instruction attributes: " + e.what());
  }
  return out;
}

std::vector<int> levels_of(const Instructions& ins, const data::DemoRecord& demo, const std::string& path, int i) {
  std::string key;
  for (const auto& n : demo.tuple) key += (key.empty() ? "" : "|") + n;
  auto it = ins.of_tuple.find(key);
  if (it == ins.of_tuple.end() || it->second.size() != ins.vocab.size())
    throw data::DataError(path + ": data/demo_" + std::to_string(i) + ": tuple " + key + " has no instruction");
  std::vector<int> levels;
  for (size_t s = 0; s < ins.vocab.size(); ++s) {
    const auto& slot = ins.vocab[s];
    auto pos = std::find(slot.begin(), slot.end(), it->second[s]);
    if (pos == slot.end())
      throw data::DataError(path + ": data/demo_" + std::to_string(i) + ": level " + it->second[s] + " not in slot " +
                            std::to_string(s));
    levels.push_back(static_cast<int>(pos - slot.begin()));
  }
  return levels;
}

// One demo in the network's layout (column per step), observations in the policy's mode: rgb
// through the pretrained pose encoder when there is one, else through the random one.
nn::Demo to_nn_demo(const data::DemoRecord& d, const std::string& obs, const nn::FrozenEncoder* encoder,
                    const nn::PoseEncoder* pose, int entities) {
  nn::Demo out;
  const int T = d.steps;
  if (pose) {
    out.obs = pose->encode({d.agentview_image.data(), d.robot0_eye_in_hand_image.data()}, T);
  } else if (obs == "rgb") {
    out.obs = experiment::rgb_tokens(*encoder, d.agentview_image.data(), d.robot0_eye_in_hand_image.data(), T);
  } else {
    out.obs = experiment::state_tokens(d.object.data(), T, d.object_dim(), entities);
  }
  out.proprio = experiment::proprio_tokens(d.robot0_eef_pos.data(), d.robot0_eef_quat.data(),
                                           d.robot0_gripper_qpos.data(), T);
  out.actions = Eigen::Map<const Eigen::MatrixXf>(d.actions.data(), 7, T);
  return out;
}

struct TrainingData {
  nn::Dataset data;
  Instructions instructions;
};

// 16 hex digits of a hash of an encoder's weights: it names the encoder in a policy's key.
std::string weights_key(const nn::PoseEncoder& e) {
  base::Fnv1a h;
  h.add(e.params().value.data(), sizeof(float) * static_cast<std::size_t>(e.params().value.size()));
  return h.hex();
}

// Converted datasets of this process, keyed by dataset key, observation mode and pose encoder:
// the frozen encoder's features of a dataset are computed once.
std::map<std::string, std::shared_ptr<const TrainingData>>& converted() {
  static std::map<std::string, std::shared_ptr<const TrainingData>> cache;
  return cache;
}

int entities_of(const data::Dataset& d) {
  json env = json::parse(d.info().env_args);
  const json& scene = env.at("env_kwargs").at("scene");
  return static_cast<int>(scene.at("objects").size() + scene.at("receptacles").size() + scene.at("buttons").size());
}

nn::EncoderConfig encoder_for(const data::Dataset& d) {
  json env = json::parse(d.info().env_args);
  nn::EncoderConfig cfg;
  cfg.height = env.at("env_kwargs").at("camera_height").get<int>();
  cfg.width = env.at("env_kwargs").at("camera_width").get<int>();
  cfg.patch = cfg.height % 14 == 0 ? 14 : (cfg.height % 8 == 0 ? 8 : cfg.height);
  return cfg;
}

std::shared_ptr<const TrainingData> training_data(const data::Dataset& d, const std::string& obs,
                                                  const nn::PoseEncoder* pose = nullptr) {
  std::string key = d.info().key + "/" + obs;
  if (pose) key += "/pose-" + weights_key(*pose);  // one loaded again from the cache converts nothing twice
  auto& cache = converted();
  if (auto it = cache.find(key); it != cache.end()) return it->second;
  auto td = std::make_shared<TrainingData>();
  td->instructions = instructions_of(d);
  std::unique_ptr<nn::FrozenEncoder> encoder;
  if (obs == "rgb" && !pose) encoder = std::make_unique<nn::FrozenEncoder>(encoder_for(d));
  const int entities = entities_of(d);
  experiment::Progress progress(obs == "rgb" ? "encode frames" : "load demos", d.size(), "demos");
  for (int i = 0; i < d.size(); ++i) {
    data::DemoRecord demo = d.read(i, obs == "rgb");
    if (obs == "rgb" && demo.image_height == 0)
      throw data::DataError(d.path() + ": made with images: false, so obs: \"rgb\" cannot train on it");
    nn::Demo nd = to_nn_demo(demo, obs, encoder.get(), pose, entities);
    nd.instruction = levels_of(td->instructions, demo, d.path(), i);
    td->data.demos.push_back(std::move(nd));
    progress.update(i + 1);
  }
  progress.finish();
  cache[key] = td;
  return td;
}

const std::vector<std::string> kModelKeys = {"width", "heads", "qformer_layers", "head_layers", "mlp_ratio", "chunk"};

void apply_model(const CallArgs& a, nn::PolicyConfig& cfg) {
  const Value* v = a.keyword("model");
  if (!v || v->is_nil()) return;
  if (v->type() != Type::Record) a.type_error("model", "a record like {width: 128, head_layers: 4}", *v);
  for (const auto& [k, value] : v->as<lang::RecordObj>()->fields) {
    if (!value.is_int()) a.type_error("model." + k, "an int", value);
    int x = static_cast<int>(value.as_int());
    if (k == "width") cfg.width = x;
    else if (k == "heads") cfg.heads = x;
    else if (k == "qformer_layers") cfg.qformer_layers = x;
    else if (k == "head_layers") cfg.head_layers = x;
    else if (k == "mlp_ratio") cfg.mlp_ratio = x;
    else if (k == "chunk") cfg.chunk = x;
    else throw lang::Error(a.function() + "(): model has no setting '" + k + "'" + lang::suggest(k, kModelKeys));
  }
  try {
    cfg.validate();
  } catch (const std::invalid_argument& e) {
    throw lang::Error(a.function() + "(): model: " + e.what());
  }
}

// The schedule keywords train_policy and finetune share; `describe` collects them for the key.
nn::TrainOptions train_options(Interpreter& in, const CallArgs& a, json& describe, int default_steps, double default_lr) {
  nn::TrainOptions o;
  o.steps = static_cast<int>(a.get_int(CallArgs::keyword_only, "steps", default_steps));
  o.batch = static_cast<int>(a.get_int(CallArgs::keyword_only, "batch", 64));
  o.lr = a.get_number(CallArgs::keyword_only, "lr", default_lr);
  o.warmup = static_cast<int>(a.get_int(CallArgs::keyword_only, "warmup", std::min(100, o.steps / 10)));
  o.ema = a.get_number(CallArgs::keyword_only, "ema", 0.0);
  o.threads = static_cast<int>(a.get_int(CallArgs::keyword_only, "threads", 1));
  o.seed = seed_of(in, a);
  // Planned demos all start from one pose, so only their first steps say which object the
  // instruction names; later, where the hand is heading tells it too, and those windows teach
  // the policy to ignore the instruction. The first steps of each stage are drawn 16 times per
  // epoch: at 4, the diagonal Pick-and-Place policy of the quickstart's scale missed its object
  // on half the training seeds (scripts/seed_sweep.tess, docs/results/seed_sweep.md). The
  // entity and instruction embeddings start at unit scale so that their identity is not
  // drowned by the pose features.
  o.start_steps = static_cast<int>(a.get_int(CallArgs::keyword_only, "start_steps", 16));
  o.start_repeat = static_cast<int>(a.get_int(CallArgs::keyword_only, "start_repeat", 16));
  o.identity_init = a.get_number(CallArgs::keyword_only, "identity_init", 1.0);
  // How often a training checkpoint is written: it changes only what a killed run redoes, not the
  // result, so it is not part of the key.
  o.checkpoint_every = static_cast<int>(a.get_int(CallArgs::keyword_only, "checkpoint_every", 1000));
  std::string time = a.get_string(CallArgs::keyword_only, "time", "uniform");
  if (time == "beta") o.time = nn::TimeSampling::Beta;
  else if (time != "uniform") throw lang::Error(a.function() + "(): time must be \"uniform\" or \"beta\"");
  if (o.steps < 1 || o.batch < 1 || o.threads < 1 || o.warmup < 0 || !(o.lr > 0) || o.ema < 0 || o.ema >= 1 ||
      o.start_steps < 0 || o.start_repeat < 1 || !(o.identity_init > 0) || o.checkpoint_every < 1)
    throw lang::Error(a.function() + "(): steps, batch, threads, start_repeat and checkpoint_every must be 1 or more, "
                      "start_steps 0 or more, lr and identity_init above 0, ema in [0, 1)");
  describe["steps"] = o.steps;
  describe["batch"] = o.batch;
  describe["lr"] = o.lr;
  describe["warmup"] = o.warmup;
  describe["ema"] = o.ema;
  describe["threads"] = o.threads;
  describe["seed"] = o.seed;
  describe["time"] = time;
  describe["start"] = {o.start_steps, o.start_repeat};
  describe["identity_init"] = o.identity_init;
  return o;
}

// Training progress on the terminal: steps done, rate, time left and the running loss.
void show_progress(nn::TrainOptions& o, experiment::Progress& progress) {
  o.progress_every = std::max(1, std::min(50, o.steps / 100));
  o.progress = [&progress](const nn::TrainProgress& p) {
    char loss[32];
    std::snprintf(loss, sizeof loss, "loss %.4f", p.loss);
    progress.update(p.step, loss);
  };
}

// The cached policy of this description, or a new one from `train` (which trains with `opts`,
// its progress shown on the terminal). Training checkpoints go to the cache file's name plus
// ".partial" and training resumes from one; an unreadable one is reported, removed, and training
// starts again from step 0. It is removed once the policy is saved. Another run training the same
// policy is waited for, and its policy used.
Value cached_or_train(Interpreter& in, const std::string& kind, const json& describe, nn::TrainOptions& opts,
                      const std::function<PolicyValue*()>& train) {
  const std::string key = cache_key(describe.dump());
  const fs::path path = cache_dir(in) / (kind + "-" + key + ".tpol");
  const std::string partial = path.string() + ".partial";
  const std::string stage = kind == "policy" ? "train" : kind;  // what the log and progress line call it
  const StageTimer timer(in, stage, path);
  const auto lock =
      lock_unless_made(path, stage, [&] { return fs::exists(path) && fs::exists(path.string() + ".json"); });
  if (!lock) {
    Value cached = load_policy_value(path.string());
    timer.cached();
    return cached;
  }
  for (const std::string& file : {path.string(), path.string() + ".json", partial}) lock->remove_temporaries(file);
  experiment::Progress progress(stage, opts.steps, "steps");
  show_progress(opts, progress);
  opts.checkpoint_path = partial;
  opts.resumed = [&](int step) {
    progress.resume_at(step);
    std::fprintf(stderr, "%s %s-%s: resuming from step %d of %d (an interrupted run's checkpoint)\n", stage.c_str(),
                 kind.c_str(), key.c_str(), step, opts.steps);
  };
  PolicyValue* p = nullptr;
  try {
    p = train();
  } catch (const nn::CheckpointError& e) {
    if (std::string(e.what()).rfind("checkpoint '" + partial + "'", 0) != 0) throw;
    std::fprintf(stderr, "warning: %s; training starts again from step 0\n", e.what());
    fs::remove(partial);
    p = train();
  }
  Value result(p);
  p->key = key;
  save_policy_value(*p, path.string());
  std::error_code ec;
  fs::remove(partial, ec);  // a leftover only costs disk: the finished policy is what a rerun finds
  timer.made(opts.steps, "steps");
  return result;
}

}  // namespace

std::string PolicyValue::repr() const {
  std::ostringstream out;
  out << "policy (" << obs << " observations, " << policy->model->params().size() << " parameters, "
      << policy->losses.size() << " training steps";
  if (!policy->losses.empty()) out << ", last loss " << lang::format_float(policy->losses.back());
  out << ")";
  return out.str();
}

std::vector<std::string> PolicyValue::field_names() const { return {"obs", "losses", "steps", "parameters", "key"}; }

bool PolicyValue::get_field(const std::string& name, Value& out) const {
  if (name == "obs") out = lang::make_string(obs);
  else if (name == "steps") out = Value::integer(static_cast<int64_t>(policy->losses.size()));
  else if (name == "parameters") out = Value::integer(static_cast<int64_t>(policy->model->params().size()));
  else if (name == "key") out = lang::make_string(key);
  else if (name == "losses") {
    std::vector<Value> xs;
    for (float l : policy->losses) xs.push_back(Value::number(l));
    out = lang::make_list(std::move(xs));
  } else {
    return false;
  }
  return true;
}

const PolicyValue& policy_arg(const CallArgs& a, size_t i, std::string_view name) {
  const Value& v = a.get(i, name);
  if (v.type() == Type::Native)
    if (auto* p = dynamic_cast<PolicyValue*>(v.as<lang::NativeObject>())) return *p;
  a.type_error(name, "a policy", v);
}

// The sidecar's text is kept inside the checkpoint too, under its checksum, so that load can
// tell an edited sidecar.
void save_policy_value(const PolicyValue& p, const std::string& path) {
  const std::string sidecar = json{{"obs", p.obs}, {"vocab", p.vocab}, {"key", p.key}}.dump(1) + "\n";
  nn::save_policy(*p.policy, path, &sidecar);
  design::write_text_file(path + ".json", sidecar);
}

namespace {

// A sidecar of a checkpoint older than version 4 (which holds no copy of it) is checked against
// what the checkpoint records: an image encoder exactly when obs is "rgb", and in each
// instruction slot as many levels as the network embeds.
void check_sidecar(const PolicyValue& p, const std::string& path) {
  const std::string where = "policy '" + path + ".json': ";
  if (p.obs != "state" && p.obs != "rgb")
    throw std::runtime_error(where + "obs is \"" + p.obs + "\", not \"state\" or \"rgb\"");
  const bool rgb = p.policy->encoder.has_value() || p.policy->pose_encoder != nullptr;
  if ((p.obs == "rgb") != rgb)
    throw std::runtime_error(where + "obs \"" + p.obs + "\" does not match the checkpoint '" + path + "', which is " +
                             (rgb ? "an rgb policy (it has an image encoder)" : "a state policy (it has no image encoder)"));
  const std::vector<int>& levels = p.policy->config.levels;
  if (p.vocab.size() != levels.size())
    throw std::runtime_error(where + "vocab has " + std::to_string(p.vocab.size()) +
                             " instruction slots, the checkpoint '" + path + "' has " + std::to_string(levels.size()));
  for (size_t s = 0; s < levels.size(); ++s)
    if (p.vocab[s].size() != static_cast<size_t>(levels[s]))
      throw std::runtime_error(where + "vocab slot " + std::to_string(s) + " has " + std::to_string(p.vocab[s].size()) +
                               " levels, the checkpoint '" + path + "' has " + std::to_string(levels[s]));
}

}  // namespace

Value load_policy_value(const std::string& path) {
  return guarded("load", [&] {
    auto p = new PolicyValue();
    Value result(p);
    p->policy = std::make_shared<const nn::Policy>(nn::load_policy(path));
    std::ifstream in(path + ".json");
    if (!in) throw std::runtime_error("policy '" + path + "': its description '" + path + ".json' is missing");
    try {
      json j = json::parse(in);
      // Checkpoints since version 4 keep the sidecar's text: it must say the same.
      const std::string& kept = p->policy->description;
      if (!kept.empty() && json::parse(kept) != j)
        throw std::runtime_error("policy '" + path + ".json' differs from the description kept inside the checkpoint '" + path +
                                 "' (was it edited?); the checkpoint's says " + json::parse(kept).dump());
      p->obs = j.at("obs").get<std::string>();
      p->vocab = j.at("vocab").get<std::vector<std::vector<std::string>>>();
      p->key = j.at("key").get<std::string>();
    } catch (const json::exception& e) {
      throw std::runtime_error("policy '" + path + ".json': " + e.what());
    }
    check_sidecar(*p, path);
    return result;
  });
}

void define_policy_builtins(Interpreter& in) {
  in.define("experiments",
            "train_policy(data, obs: \"state\", steps: 2000, batch: 64, lr: 0.0003, warmup: nil, ema: 0, "
            "time: \"uniform\", threads: 1, seed: nil, model: nil, relative: nil, start_steps: 16, start_repeat: 16, "
            "identity_init: 1.0, checkpoint_every: 1000, encoder: \"pose\", encoder_steps: 8000, encoder_layouts: 8000)",
            "Trains a flow-matching policy from scratch on a dataset (cached); its losses are the loss curve.",
            [](Interpreter& in, CallArgs& a) {
              a.expect_count(1, 1);
              const DatasetValue& d = dataset_arg(a, 0, "data");
              std::string obs = a.get_string(CallArgs::keyword_only, "obs", "state");
              if (obs != "state" && obs != "rgb") throw lang::Error("train_policy(): obs must be \"state\" or \"rgb\"");
              json describe{{"data", d.data->info().key}, {"obs", obs}};
              // rgb: the pose encoder pretrained on the dataset's frames, or the frozen random one.
              const std::string encoder = a.get_string(CallArgs::keyword_only, "encoder", "pose");
              const int encoder_steps = static_cast<int>(a.get_int(CallArgs::keyword_only, "encoder_steps", 8000));
              const int encoder_layouts = static_cast<int>(a.get_int(CallArgs::keyword_only, "encoder_layouts", 8000));
              if (encoder != "pose" && encoder != "random")
                throw lang::Error("train_policy(): encoder must be \"pose\" or \"random\"" + lang::suggest(encoder, {"pose", "random"}));
              auto given = [&](const char* k) { return a.keyword(k) && !a.keyword(k)->is_nil(); };
              if (obs != "rgb" && (given("encoder") || given("encoder_steps") || given("encoder_layouts")))
                throw lang::Error("train_policy(): encoder, encoder_steps and encoder_layouts apply to obs: \"rgb\" only");
              if (encoder_steps < 1 || encoder_layouts < 0)
                throw lang::Error("train_policy(): encoder_steps must be 1 or more, encoder_layouts 0 or more");
              const bool pose = obs == "rgb" && encoder == "pose";
              if (pose) describe["encoder"] = {{"kind", "pose"}, {"steps", encoder_steps}, {"layouts", encoder_layouts}};
              nn::TrainOptions opts = train_options(in, a, describe, 2000, 3e-4);
              return guarded("train_policy", [&] {
                const int entities = entities_of(*d.data);
                std::shared_ptr<const nn::PoseEncoder> pose_encoder;
                if (pose) {
                  const nn::EncoderConfig camera = encoder_for(*d.data);
                  pose_encoder = pretrained_pose_encoder(in, *d.data, entities, camera.height, camera.width, encoder_steps,
                                                         encoder_layouts);
                  describe["encoder"]["weights"] = weights_key(*pose_encoder);
                }
                auto td = training_data(*d.data, obs, pose_encoder.get());
                std::vector<int> levels;
                for (const auto& slot : td->instructions.vocab) levels.push_back(static_cast<int>(slot.size()));
                // The pose encoder estimates the state tokens, so its policy is shaped as a state one.
                nn::PolicyConfig cfg = obs == "rgb" && !pose ? nn::rgb_config(nn::FrozenEncoder(encoder_for(*d.data)), levels)
                                                             : nn::state_config(entities, levels);
                // Object positions seen from the hand: the same function in every layout.
                cfg.relative_positions = a.get_bool(CallArgs::keyword_only, "relative", obs == "state" || pose);
                apply_model(a, cfg);
                describe["model"] = cfg.describe();
                return cached_or_train(in, "policy", describe, opts, [&] {
                  auto p = new PolicyValue();
                  auto trained = std::make_shared<nn::Policy>(nn::train_policy(td->data, cfg, opts));
                  if (obs == "rgb" && !pose) trained->encoder = encoder_for(*d.data);
                  trained->pose_encoder = pose_encoder;
                  p->policy = trained;
                  p->obs = obs;
                  p->vocab = td->instructions.vocab;
                  return p;
                });
              });
            });
  in.define("experiments",
            "finetune(policy, data, steps: 1000, lr: 0.001, batch: 64, warmup: nil, ema: 0, time: \"uniform\", "
            "threads: 1, freeze: [], seed: nil, start_steps: 16, start_repeat: 16, checkpoint_every: 1000)",
            "Continues training a policy on new data from its weights, optimizer and normalisation (cached).",
            [](Interpreter& in, CallArgs& a) {
              a.expect_count(2, 2);
              const PolicyValue& base = policy_arg(a, 0, "policy");
              const DatasetValue& d = dataset_arg(a, 1, "data");
              json describe{{"policy", base.key}, {"data", d.data->info().key}};
              nn::TrainOptions opts = train_options(in, a, describe, 1000, 1e-3);
              if (const Value* f = a.keyword("freeze"); f && !f->is_nil()) {
                if (f->type() != Type::List) a.type_error("freeze", "a list of parameter-name prefixes", *f);
                for (const Value& v : f->as<lang::ListObj>()->items) {
                  if (v.type() != Type::String) a.type_error("freeze", "a list of parameter-name prefixes", v);
                  opts.freeze.push_back(v.as<lang::StringObj>()->text);
                }
              }
              describe["freeze"] = opts.freeze;
              return guarded("finetune", [&] {
                auto td = training_data(*d.data, base.obs, base.policy->pose_encoder.get());
                if (td->instructions.vocab != base.vocab)
                  throw lang::Error("finetune(): the dataset's instruction levels differ from the policy's");
                return cached_or_train(in, "finetune", describe, opts, [&] {
                  const nn::Policy& src = *base.policy;
                  auto copy = std::make_shared<nn::Policy>(src.config);
                  copy->model->params().value = src.model->params().value;
                  copy->norm = src.norm;
                  copy->optimizer = src.optimizer;
                  copy->ema = src.ema;
                  copy->losses = src.losses;
                  copy->encoder = src.encoder;
                  copy->pose_encoder = src.pose_encoder;
                  nn::finetune(*copy, td->data, opts);
                  auto p = new PolicyValue();
                  p->policy = copy;
                  p->obs = base.obs;
                  p->vocab = base.vocab;
                  return p;
                });
              });
            });
}

}  // namespace tess::runtime
