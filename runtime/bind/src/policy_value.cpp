// train_policy and finetune in the language: their arguments become the train and finetune
// stages (experiment/training.hpp) and the key description of everything that makes the policy.
#include "tess/runtime/policy_value.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>

#include "tess/experiment/stage.hpp"
#include "tess/experiment/training.hpp"
#include "tess/nn/observation.hpp"
#include "tess/nn/reliance.hpp"
#include "tess/runtime/dataset_value.hpp"
#include "tess/runtime/design_value.hpp"
#include "tess/runtime/task_value.hpp"

namespace tess::runtime {

using lang::CallArgs;
using lang::Interpreter;
using lang::Type;
using lang::Value;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

// The int settings of the record keyword `name` (nil: none), each written where `fields` says
// its name goes; a setting not among them is an error naming the nearest.
void set_int_fields(const CallArgs& a, const std::string& name, const char* example,
                    const std::vector<std::pair<std::string, int*>>& fields) {
  const Value* v = a.keyword(name);
  if (!v || v->is_nil()) return;
  if (v->type() != Type::Record) a.type_error(name, example, *v);
  std::vector<std::string> names;
  for (const auto& f : fields) names.push_back(f.first);
  for (const auto& [k, value] : v->as<lang::RecordObj>()->fields) {
    if (!value.is_int()) a.type_error(name + "." + k, "an int", value);
    const auto f =
        std::find_if(fields.begin(), fields.end(), [&](const auto& f) { return f.first == k; });
    if (f == fields.end())
      throw lang::Error(a.function() + "(): " + name + " has no setting '" + k + "'" +
                        lang::suggest(k, names));
    *f->second = static_cast<int>(value.as_int());
  }
}

void apply_model(const CallArgs& a, nn::PolicyConfig& cfg) {
  set_int_fields(a, "model", "a record like {width: 128, head_layers: 4}",
                 {{"width", &cfg.width},
                  {"heads", &cfg.heads},
                  {"qformer_layers", &cfg.qformer_layers},
                  {"head_layers", &cfg.head_layers},
                  {"mlp_ratio", &cfg.mlp_ratio},
                  {"chunk", &cfg.chunk}});
  try {
    cfg.validate();
  } catch (const std::invalid_argument& e) {
    throw lang::Error(a.function() + "(): model: " + e.what());
  }
}

// The schedule keywords train_policy and finetune share; `describe` collects them for the key.
nn::TrainOptions train_options(Interpreter& in, const CallArgs& a, json& describe,
                               int default_steps, double default_lr) {
  nn::TrainOptions o;
  o.steps = static_cast<int>(a.get_int(CallArgs::keyword_only, "steps", default_steps));
  o.batch = static_cast<int>(a.get_int(CallArgs::keyword_only, "batch", 64));
  o.lr = a.get_number(CallArgs::keyword_only, "lr", default_lr);
  o.warmup =
      static_cast<int>(a.get_int(CallArgs::keyword_only, "warmup", std::min(100, o.steps / 10)));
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
  o.start_grasps = a.get_bool(CallArgs::keyword_only, "start_grasps", false);
  o.starts_first = static_cast<int>(a.get_int(CallArgs::keyword_only, "starts_first", 0));
  o.identity_init = a.get_number(CallArgs::keyword_only, "identity_init", 1.0);
  // How often a training checkpoint is written: it changes only what a killed run redoes, not the
  // result, so it is not part of the key.
  o.checkpoint_every =
      static_cast<int>(a.get_int(CallArgs::keyword_only, "checkpoint_every", 1000));
  std::string time = a.get_string(CallArgs::keyword_only, "time", "uniform");
  if (time == "beta")
    o.time = nn::TimeSampling::Beta;
  else if (time != "uniform")
    throw lang::Error(a.function() + "(): time must be \"uniform\" or \"beta\"");
  if (o.steps < 1 || o.batch < 1 || o.threads < 1 || o.warmup < 0 || !(o.lr > 0) || o.ema < 0 ||
      o.ema >= 1 || o.start_steps < 0 || o.start_repeat < 1 || !(o.identity_init > 0) ||
      o.checkpoint_every < 1 || o.starts_first < 0 || (o.starts_first > 0 && o.start_steps == 0))
    throw lang::Error(
        a.function() +
        "(): steps, batch, threads, start_repeat and checkpoint_every must be 1 or more, "
        "start_steps and starts_first 0 or more (starts_first needs start_steps), lr and "
        "identity_init above 0, ema in [0, 1)");
  describe["steps"] = o.steps;
  describe["batch"] = o.batch;
  describe["lr"] = o.lr;
  describe["warmup"] = o.warmup;
  describe["ema"] = o.ema;
  describe["threads"] = o.threads;
  describe["seed"] = o.seed;
  describe["time"] = time;
  describe["start"] = {o.start_steps, o.start_repeat, "shared by a demo's stages"};
  if (o.start_grasps) describe["start"].push_back("and grasps");  // absent: the keys before it
  if (o.starts_first > 0) describe["starts_first"] = o.starts_first;
  describe["identity_init"] = o.identity_init;
  return o;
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

std::vector<std::string> PolicyValue::field_names() const {
  return {"obs", "losses", "steps", "parameters", "key"};
}

bool PolicyValue::get_field(const std::string& name, Value& out) const {
  if (name == "obs")
    out = lang::make_string(obs);
  else if (name == "steps")
    out = Value::integer(static_cast<int64_t>(policy->losses.size()));
  else if (name == "parameters")
    out = Value::integer(static_cast<int64_t>(policy->model->params().size()));
  else if (name == "key")
    out = lang::make_string(key);
  else if (name == "losses") {
    std::vector<Value> xs;
    for (float l : policy->losses) xs.push_back(Value::number(l));
    out = lang::make_list(std::move(xs));
  } else {
    return false;
  }
  return true;
}

void check_vocab(Interpreter& in, const PolicyValue& p, const TaskValue& t, const std::string& fn) {
  if (p.vocab != t.vocab(in).slots)
    throw lang::Error(fn + "(): the policy was trained with other instruction levels than task " +
                      t.name + " gives");
}

experiment::PosePretraining pose_pretraining_settings(const CallArgs& a) {
  experiment::PosePretraining p;
  p.steps = static_cast<int>(a.get_int(CallArgs::keyword_only, "encoder_steps", 8000));
  p.layouts = static_cast<int>(a.get_int(CallArgs::keyword_only, "encoder_layouts", 8000));
  p.grasps = static_cast<int>(a.get_int(CallArgs::keyword_only, "encoder_grasps", 0));
  if (p.steps < 1 || p.layouts < 0 || p.grasps < 0)
    throw lang::Error(a.function() +
                      "(): encoder_steps must be 1 or more, encoder_layouts and encoder_grasps 0 "
                      "or more");
  p.near_weight = a.get_number(CallArgs::keyword_only, "encoder_near_weight", 1.0);
  if (!(p.near_weight > 0) || !std::isfinite(p.near_weight))
    throw lang::Error(a.function() + "(): encoder_near_weight must be a positive number");
  // encoder_model: {channels, features, hidden}, the pose encoder's widths (pose_encoder.hpp).
  set_int_fields(a, "encoder_model", "a record like {channels: 32, features: 64, hidden: 512}",
                 {{"channels", &p.channels}, {"features", &p.features}, {"hidden", &p.hidden}});
  for (const int x : {p.channels, p.features, p.hidden})
    if (x < 1 || x > 1024)
      throw lang::Error(a.function() + "(): encoder_model's widths must be 1 to 1024, got " +
                        std::to_string(x));
  return p;
}

bool pretrains_pose_encoder(std::string_view obs, std::string_view encoder) {
  return obs == "rgb" && encoder != "random";
}

const PolicyValue& policy_arg(const CallArgs& a, size_t i, std::string_view name) {
  const Value& v = a.get(i, name);
  if (v.type() == Type::Native)
    if (auto* p = dynamic_cast<PolicyValue*>(v.as<lang::NativeObject>())) return *p;
  a.type_error(name, "a policy", v);
}

void save_policy_value(const PolicyValue& p, const std::string& path) {
  experiment::save_trained_policy(p, path);
}

Value load_policy_value(const std::string& path) {
  return guarded("load", [&] {
    return lang::make_native<PolicyValue>(experiment::load_trained_policy(path));
  });
}

// The policy a training stage submitted to a cluster will be: its file and what is known of it
// before (a network of its shape, untrained, stands in for the weights).
Value promised_policy(const experiment::Stage& stage, const nn::PolicyConfig& config,
                      const std::string& obs, const experiment::Vocabulary& vocab) {
  experiment::TrainedPolicy p;
  p.policy = std::make_shared<const nn::Policy>(config);
  p.obs = obs;
  p.vocab = vocab;
  p.key = stage.key;
  p.path = stage.output.string();
  Value v = lang::make_native<PolicyValue>(std::move(p));
  static_cast<PolicyValue*>(v.as<lang::NativeObject>())->promised = true;
  return v;
}

// A training run takes as many cores as its threads.
int training_cores(const CallArgs& a) {
  const Value* t = a.keyword("threads");
  return t && t->is_int() ? static_cast<int>(t->as_int()) : 1;
}

void define_policy_builtins(Interpreter& in, const std::shared_ptr<StageCalls>& calls) {
  // Datasets this interpreter converted into training data, shared by its train and finetune calls.
  auto converted = std::make_shared<experiment::TrainingDataCache>();
  define_stage_builtin(
      in, calls, "experiments",
      "train_policy(data, obs: \"state\", steps: 2000, batch: 64, lr: 0.0003, warmup: nil, ema: 0, "
      "time: \"uniform\", threads: 1, seed: nil, model: nil, relative: nil, start_steps: 16, "
      "start_repeat: 16, start_grasps: false, starts_first: 0, "
      "identity_init: 1.0, checkpoint_every: 1000, encoder: \"pose\", encoder_steps: 8000, "
      "encoder_layouts: 8000, encoder_grasps: 0, encoder_near_weight: 1, encoder_model: nil, "
      "encoder_lr: 0, "
      "encoder_supervision: 1.0, "
      "encoder_shift: 0, "
      "obs_noise: 0, train_on: \"estimates\")",
      "Trains a flow-matching policy from scratch on a dataset (cached); its losses are the loss "
      "curve. obs_noise: m moves every entity's position by m metres of noise in each window; "
      "train_on: \"poses\" trains a pose-encoder policy on the recorded poses, to act on the "
      "encoder's estimates. encoder_grasps: n adds n layouts in which a scripted hand grasps an "
      "object "
      "to the encoder's pretraining frames; encoder_near_weight: k draws its frames with an object "
      "within 12 cm of the hand k times as often as the others; encoder_model: {channels: 16, "
      "features: 32, hidden: "
      "256} sets its widths. start_grasps: true draws the first start_steps steps "
      "after every grasp as often as those of a stage (where a carried object's receptacle is "
      "chosen). starts_first: k draws the first k steps' batches from those stage-start windows "
      "alone, so that the instruction is read before the rest of the data is seen.",
      [converted](Interpreter& in, CallArgs& a) {
        a.expect_count(1, 1);
        const DatasetValue& d = dataset_arg(a, 0, "data");
        std::string obs = a.get_string(CallArgs::keyword_only, "obs", "state");
        if (obs != "state" && obs != "rgb")
          throw lang::Error("train_policy(): obs must be \"state\" or \"rgb\"");
        json describe{{"data", d.info().key}, {"obs", obs}};
        // rgb: the pose encoder pretrained on the dataset's frames (its keypoints read beside its
        // estimates with "pose_keypoints"), or the frozen random one.
        const std::string encoder = a.get_string(CallArgs::keyword_only, "encoder", "pose");
        if (encoder != "pose" && encoder != "pose_keypoints" && encoder != "random")
          throw lang::Error(
              "train_policy(): encoder must be \"pose\", \"pose_keypoints\" or \"random\"" +
              lang::suggest(encoder, {"pose", "pose_keypoints", "random"}));
        // A keyword of `keys` given where it has no effect (`applies` false) is an error naming it.
        auto only_where = [&](std::initializer_list<const char*> keys, bool applies,
                              const char* what) {
          for (const char* k : keys)
            if (!applies && a.keyword(k) && !a.keyword(k)->is_nil())
              throw lang::Error(std::string("train_policy(): ") + k + what);
        };
        only_where({"encoder"}, obs == "rgb",
                   " chooses a camera policy's image encoder: it needs obs: \"rgb\"");
        const bool pose = pretrains_pose_encoder(obs, encoder);
        only_where({"encoder_steps", "encoder_layouts", "encoder_grasps", "encoder_near_weight",
                    "encoder_model"},
                   pose,
                   " sets the pose encoder's pretraining: it needs obs: \"rgb\" and encoder: "
                   "\"pose\" or \"pose_keypoints\"");
        experiment::PosePretraining pretraining = pose_pretraining_settings(a);
        if (pose)
          describe["encoder"] = {
              {"kind", encoder}, {"steps", pretraining.steps}, {"layouts", pretraining.layouts}};
        if (pose && pretraining.grasps > 0) describe["encoder"]["grasps"] = pretraining.grasps;
        if (pose && pretraining.near_weight != 1)
          describe["encoder"]["near_weight"] = pretraining.near_weight;
        nn::TrainOptions opts = train_options(in, a, describe, 2000, 3e-4);
        // The pose encoder trained with the policy, end to end, from its pretrained weights.
        opts.encoder_lr = a.get_number(CallArgs::keyword_only, "encoder_lr", 0.0);
        if (!(opts.encoder_lr >= 0) || !std::isfinite(opts.encoder_lr))
          throw lang::Error("train_policy(): encoder_lr must be 0 (frozen) or more");
        if (opts.encoder_lr > 0 && !(pose && encoder == "pose"))
          throw lang::Error(
              "train_policy(): encoder_lr trains the pose encoder with the policy; it needs obs: "
              "\"rgb\" and encoder: \"pose\"");
        only_where({"encoder_supervision", "encoder_shift"}, opts.encoder_lr > 0,
                   " sets how the pose encoder trains with the policy: it needs encoder_lr above 0 "
                   "(the encoder is frozen without it)");
        // And, so that it does not learn the demos' few layouts by heart, the pretraining's
        // regression on its frames of many layouts beside the flow loss, at this weight.
        const double supervision = a.get_number(CallArgs::keyword_only, "encoder_supervision", 1.0);
        if (!(supervision >= 0) || !std::isfinite(supervision))
          throw lang::Error("train_policy(): encoder_supervision must be 0 (none) or more");
        opts.encoder_shift =
            static_cast<int>(a.get_int(CallArgs::keyword_only, "encoder_shift", 0));
        if (opts.encoder_shift < 0)
          throw lang::Error("train_policy(): encoder_shift must be 0 (none) or more pixels");
        // Perception error to train against: state and pose-encoder tokens carry positions.
        opts.obs_noise = a.get_number(CallArgs::keyword_only, "obs_noise", 0.0);
        if (!(opts.obs_noise >= 0) || !std::isfinite(opts.obs_noise))
          throw lang::Error("train_policy(): obs_noise is metres, finite, 0 or more");
        if (opts.obs_noise > 0 && obs == "rgb" && !pose)
          throw lang::Error(
              "train_policy(): obs_noise moves the entities' positions, and encoder: \"random\" "
              "gives patch features; use obs: \"state\" or a pose encoder");
        if (opts.obs_noise > 0) describe["obs_noise"] = opts.obs_noise;
        // A pose-encoder policy taught from the recorded poses, as a state policy is (privileged
        // training), that reads the frozen encoder's estimates only when it acts.
        const std::string train_on = a.get_string(CallArgs::keyword_only, "train_on", "estimates");
        if (train_on != "estimates" && train_on != "poses")
          throw lang::Error("train_policy(): train_on must be \"estimates\" or \"poses\"" +
                            lang::suggest(train_on, {"estimates", "poses"}));
        const bool true_poses = train_on == "poses";
        if (true_poses && !(pose && encoder == "pose" && opts.encoder_lr == 0))
          throw lang::Error(
              "train_policy(): train_on: \"poses\" needs obs: \"rgb\" with the frozen pose "
              "encoder (encoder: \"pose\", encoder_lr: 0)");
        if (true_poses) describe["train_on"] = train_on;
        if (opts.encoder_lr > 0) {
          describe["encoder"]["lr"] = opts.encoder_lr;
          if (supervision > 0) describe["encoder"]["supervision"] = supervision;
          if (opts.encoder_shift > 0) describe["encoder"]["shift"] = opts.encoder_shift;
        }
        return guarded("train_policy", [&] {
          const experiment::DemosFacts facts = experiment::demos_facts(d.info(), d.path());
          const int entities = facts.entities();
          std::vector<int> levels;
          for (const auto& slot : facts.vocab) levels.push_back(static_cast<int>(slot.size()));
          // The pose encoder estimates the state tokens, so its policy is shaped as a state one.
          nn::PolicyConfig cfg =
              obs == "rgb" && !pose
                  ? nn::rgb_config(nn::FrozenEncoder(experiment::encoder_for(facts)), levels)
                  : nn::pose_config(entities, levels, encoder == "pose_keypoints" && pose);
          // Object positions seen from the hand: the same function in every layout.
          cfg.relative_positions =
              a.get_bool(CallArgs::keyword_only, "relative", obs == "state" || pose);
          apply_model(a, cfg);
          describe["model"] = cfg.describe();
          experiment::StageContext context = stage_context(in);
          experiment::Training t;
          t.data = d.path();
          t.loaded_data = d.data;
          t.obs = obs;
          if (pose) {
            const nn::EncoderConfig camera = experiment::encoder_for(facts);
            pretraining.data = d.path();
            pretraining.data_key = d.info().key;
            pretraining.height = camera.height;
            pretraining.width = camera.width;
            pretraining.entities = entities;
            const experiment::PretrainedEncoder e =
                experiment::pretrained_pose_encoder(context, pretraining, d.data.get());
            // The dataset is made now: a cluster job need not wait for it (nor could it, once
            // the controller has forgotten a job that ended minutes ago).
            context.slurm_after.clear();
            t.pose_encoder = e.path;
            t.loaded_encoder = e.encoder;
            t.supervision_weight = opts.encoder_lr > 0 ? supervision : 0;
            t.supervision_layouts = pretraining.layouts;
            t.supervision_grasps = pretraining.grasps;
            t.true_poses = true_poses;
            describe["encoder"]["weights"] = experiment::weights_key(*e.encoder);
          }
          t.config = cfg;
          t.options = opts;
          t.description = describe.dump();
          return lang::make_native<PolicyValue>(
              experiment::trained_policy(context, std::move(t), converted.get()));
        });
      },
      {.cores = training_cores,
       .promise =
           [](const experiment::Stage& stage, const CallArgs& a) {
             const auto& t = std::get<experiment::Training>(stage.inputs);
             const DatasetValue& d = dataset_arg(a, 0, "data");
             return promised_policy(stage, t.config, t.obs,
                                    experiment::demos_facts(d.info(), d.path()).vocab);
           },
       .takes_promises = true});
  define_stage_builtin(
      in, calls, "experiments",
      "finetune(policy, data, steps: 1000, lr: 0.001, batch: 64, warmup: nil, ema: 0, time: "
      "\"uniform\", "
      "threads: 1, freeze: [], seed: nil, start_steps: 16, start_repeat: 16, start_grasps: false, "
      "starts_first: 0, checkpoint_every: 1000)",
      "Continues training a policy on new data from its weights, optimizer and normalisation "
      "(cached).",
      [converted](Interpreter& in, CallArgs& a) {
        a.expect_count(2, 2);
        const PolicyValue& base = policy_arg(a, 0, "policy");
        const DatasetValue& d = dataset_arg(a, 1, "data");
        json describe{{"policy", base.key}, {"data", d.info().key}};
        nn::TrainOptions opts = train_options(in, a, describe, 1000, 1e-3);
        if (const Value* f = a.keyword("freeze"); f && !f->is_nil()) {
          if (f->type() != Type::List)
            a.type_error("freeze", "a list of parameter-name prefixes", *f);
          for (const Value& v : f->as<lang::ListObj>()->items) {
            if (v.type() != Type::String)
              a.type_error("freeze", "a list of parameter-name prefixes", v);
            opts.freeze.push_back(v.as<lang::StringObj>()->text);
          }
        }
        describe["freeze"] = opts.freeze;
        return guarded("finetune", [&] {
          experiment::Training t;
          t.finetune = true;
          t.data = d.path();
          t.loaded_data = d.data;
          t.base = base.path;
          if (!base.promised)
            t.loaded_base = std::make_shared<const experiment::TrainedPolicy>(base);
          t.options = opts;
          t.description = describe.dump();
          return lang::make_native<PolicyValue>(
              experiment::trained_policy(stage_context(in), std::move(t), converted.get()));
        });
      },
      {.cores = training_cores,
       .promise =
           [](const experiment::Stage& stage, const CallArgs& a) {
             const PolicyValue& base = policy_arg(a, 0, "policy");
             return promised_policy(stage, base.policy->config, base.obs, base.vocab);
           },
       .takes_promises = true});
  in.define(
      "experiments", "reliance(policy, data, start_steps: 16)",
      "How much the policy's predictions depend on its instruction where only the instruction "
      "can decide, the first start_steps steps of each stage of data's demos (the policy's own "
      "training data, say): per stage start, {stage, demos, windows, loss, tuple, slots} (demos: "
      "how many have that stage start; a few, for a regrasp). tuple is how "
      "many times the flow-matching loss there grows when the policy is told another of data's "
      "instructions, slots the same when one slot names another level. A policy that reads its "
      "instruction shows tens; one that blends the candidates, and misses its own tuples, near 1. "
      "A set of more than 16 tuples is told a sample of 15 others, and a stage of more than 32768 "
      "windows (2048 demos) reads that many of them.",
      [converted](Interpreter&, CallArgs& a) {
        a.expect_count(2, 2);
        const PolicyValue& p = policy_arg(a, 0, "policy");
        const DatasetValue& d = dataset_arg(a, 1, "data");
        const int64_t start_steps = a.get_int(CallArgs::keyword_only, "start_steps", 16);
        if (start_steps < 1) throw lang::Error("reliance(): start_steps must be 1 or more");
        return guarded("reliance", [&] {
          const nn::Dataset& data = converted->get(*d.data, p)->data;
          std::vector<Value> items;
          for (const nn::StageReliance& r :
               nn::instruction_reliance(*p.policy, data, static_cast<int>(start_steps))) {
            Value rec = lang::make_record();
            auto* fields = rec.as<lang::RecordObj>();
            fields->set("stage", Value::integer(r.stage + 1));
            fields->set("demos", Value::integer(r.demos));
            fields->set("windows", Value::integer(r.windows));
            fields->set("loss", Value::number(r.loss));
            fields->set("tuple", Value::number(r.other_tuple));
            std::vector<Value> slots;
            for (double x : r.other_level) slots.push_back(Value::number(x));
            fields->set("slots", lang::make_list(std::move(slots)));
            items.push_back(rec);
          }
          return lang::make_list(std::move(items));
        });
      });
}

}  // namespace tess::runtime
