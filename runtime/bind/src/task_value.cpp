// Tasks in the language: the stage primitives pick / place / press, `task(...)` binding a space
// to stages and an instruction, and `rollout` / `render` running the simulator on one tuple.
#include <algorithm>
#include <filesystem>

#include "tess/runtime/task_value.hpp"

#include "tess/base/atomic_file.hpp"
#include "tess/experiment/demos_facts.hpp"
#include "tess/experiment/evaluate.hpp"
#include "tess/experiment/slurm.hpp"
#include "tess/experiment/stage.hpp"
#include "tess/experiment/workers.hpp"
#include "tess/planner/planner.hpp"
#include "tess/runtime/design_value.hpp"
#include "tess/runtime/policy_value.hpp"
#include "tess/runtime/space_value.hpp"
#include "tess/runtime/stage_jobs.hpp"
#include "tess/sim/episode.hpp"
#include "tess/sim/oracle.hpp"
#include "tess/sim/renderer.hpp"
#include "tess/sim/scene.hpp"
#include "tess/sim/stages.hpp"

namespace tess::runtime {

using lang::CallArgs;
using lang::Interpreter;
using lang::Type;
using lang::Value;

bool StageValue::equals(const NativeObject& other) const {
  auto* o = dynamic_cast<const StageValue*>(&other);
  return o && sim::describe(o->stage) == sim::describe(stage);
}

std::vector<int> InstructionVocab::sizes() const {
  std::vector<int> out;
  for (const auto& s : slots) out.push_back(static_cast<int>(s.size()));
  return out;
}

std::string TaskValue::repr() const {
  std::string out = "task " + name + " over space " + space->name + " (";
  for (size_t i = 0; i < space->factors.size(); ++i)
    out += (i ? " x " : "") + std::to_string(space->factors[i].levels.size());
  return out + ")";
}

bool TaskValue::get_field(const std::string& field, Value& out) const {
  if (field == "name") {
    out = lang::make_string(name);
    return true;
  }
  if (field == "space") {
    out = lang::make_native<SpaceValue>(space);
    return true;
  }
  if (field == "stages") {
    out = stages_fn;
    return true;
  }
  if (field == "instruction") {
    out = instruction_fn;
    return true;
  }
  return false;
}

void TaskValue::clear_children() {
  stages_fn = Value();
  instruction_fn = Value();
}

sim::Task TaskValue::stages(Interpreter& in, const design::Tuple& t, const std::string& fn) const {
  Value list = in.call(stages_fn, {tuple_value(*space, t)});
  if (list.type() != Type::List)
    throw lang::Error(fn + "(): the task's stages function must return a list of stages, got " +
                      lang::type_name(list));
  sim::Task task;
  for (const Value& v : list.as<lang::ListObj>()->items) {
    auto* s =
        v.type() == Type::Native ? dynamic_cast<StageValue*>(v.as<lang::NativeObject>()) : nullptr;
    if (!s)
      throw lang::Error(fn + "(): stages are pick(o), place(o, r) or press(b), got " +
                        lang::type_name(v));
    task.push_back(s->stage);
  }
  if (task.empty()) throw lang::Error(fn + "(): the task has no stages");
  return task;
}

std::vector<std::string> TaskValue::instruction_names(Interpreter& in, const design::Tuple& t,
                                                      const std::string& fn) const {
  Value list = in.call(instruction_fn, {tuple_value(*space, t)});
  if (list.type() != Type::List || list.as<lang::ListObj>()->items.empty())
    throw lang::Error(
        fn + "(): the task's instruction function must return a non-empty list of levels, got " +
        lang::type_name(list));
  std::vector<std::string> names;
  for (const Value& v : list.as<lang::ListObj>()->items)
    names.push_back(v.type() == Type::String ? v.as<lang::StringObj>()->text : lang::repr(v));
  return names;
}

const InstructionVocab& TaskValue::vocab(Interpreter& in) const {
  if (vocab_) return *vocab_;
  auto vocab = std::make_unique<InstructionVocab>();
  for (const design::Tuple& t : design::full(*space, 100000).rows) {
    std::vector<std::string> names = instruction_names(in, t, "task");
    if (vocab->slots.empty()) vocab->slots.resize(names.size());
    if (names.size() != vocab->slots.size())
      throw lang::Error("task(): the instruction function gave " + std::to_string(names.size()) +
                        " levels for " + space->tuple_text(t) + " but " +
                        std::to_string(vocab->slots.size()) + " for another tuple");
    for (size_t i = 0; i < names.size(); ++i) {
      auto& slot = vocab->slots[i];
      if (std::find(slot.begin(), slot.end(), names[i]) == slot.end()) slot.push_back(names[i]);
    }
  }
  vocab_ = std::move(vocab);
  return *vocab_;
}

std::vector<int> TaskValue::instruction_levels(Interpreter& in, const design::Tuple& t,
                                               const std::string& fn) const {
  const InstructionVocab& v = vocab(in);
  try {
    return experiment::vocabulary_levels(v.slots, instruction_names(in, t, fn));
  } catch (const std::invalid_argument& e) {
    throw lang::Error(fn + "(): tuple " + space->tuple_text(t) + ": " + e.what());
  }
}

const TaskValue& task_arg(const CallArgs& a, size_t i) {
  const Value& v = a.get(i, "T");
  if (v.type() == Type::Native)
    if (auto* t = dynamic_cast<TaskValue*>(v.as<lang::NativeObject>())) return *t;
  a.type_error("T", "a task", v);
}

namespace {

const std::string& name_arg(const CallArgs& a, size_t i, std::string_view what) {
  const Value& v = a.get(i, what);
  if (v.type() != Type::String) a.type_error(what, "a level name", v);
  return v.as<lang::StringObj>()->text;
}

std::vector<std::string> string_items(const CallArgs& a, const Value& v, const std::string& what) {
  std::vector<std::string> out;
  if (v.type() != Type::List) a.type_error(what, "a list of names", v);
  for (const Value& item : v.as<lang::ListObj>()->items) {
    if (item.type() != Type::String) a.type_error(what, "a list of names", item);
    out.push_back(item.as<lang::StringObj>()->text);
  }
  return out;
}

// scene: {objects: [...], receptacles: [...], buttons: [...], camera: 84}; absent parts keep
// the paper's scene.
sim::SceneSpec scene_arg(const CallArgs& a) {
  const Value* v = a.keyword("scene");
  sim::SceneSpec defaults = sim::default_scene();
  if (!v || v->is_nil()) return defaults;
  if (v->type() != Type::Record) a.type_error("scene", "a record", *v);
  auto* r = v->as<lang::RecordObj>();
  auto names = [&](const char* key, auto&& all) {
    const Value* field = r->find(key);
    if (field) return string_items(a, *field, std::string("scene.") + key);
    std::vector<std::string> out;
    for (const auto& x : all) out.push_back(x.name);
    return out;
  };
  for (const auto& [key, value] : r->fields)
    if (key != "objects" && key != "receptacles" && key != "buttons" && key != "camera")
      throw lang::Error("task(): scene has no field '" + key + "'" +
                        lang::suggest(key, {"objects", "receptacles", "buttons", "camera"}));
  sim::SceneSpec spec;
  try {
    spec = sim::select_scene(names("objects", defaults.objects),
                             names("receptacles", defaults.receptacles),
                             names("buttons", defaults.buttons));
    if (const Value* cam = r->find("camera")) {
      if (!cam->is_int()) a.type_error("scene.camera", "an int (pixels)", *cam);
      spec.camera.width = spec.camera.height = static_cast<int>(cam->as_int());
    }
    sim::validate(spec);
  } catch (const std::invalid_argument& e) {
    throw lang::Error(std::string("task(): ") + e.what());
  }
  return spec;
}

void def(Interpreter& in, const char* signature, const char* doc, lang::NativeFn fn) {
  in.define("tasks", signature, doc, std::move(fn));
}

}  // namespace

Value outcome_value(const sim::Task& task, const sim::Outcome& o) {
  Value rec = lang::make_record();
  auto* r = rec.as<lang::RecordObj>();
  r->set("success", Value::boolean(o.success));
  std::vector<Value> stages;
  for (size_t i = 0; i < task.size(); ++i) {
    Value s = lang::make_record();
    s.as<lang::RecordObj>()->set("stage", lang::make_string(sim::describe(task[i])));
    s.as<lang::RecordObj>()->set("step", o.reached[i] ? Value::integer(*o.reached[i]) : Value());
    stages.push_back(s);
  }
  r->set("stages", lang::make_list(std::move(stages)));
  r->set("failure", o.success ? Value() : lang::make_string(sim::failure_name(o.failure)));
  r->set("failure_step", o.failure_step ? Value::integer(*o.failure_step) : Value());
  r->set("steps", Value::integer(o.steps));
  return rec;
}

int horizon_arg(const CallArgs& a) {
  const int64_t horizon =
      a.get_int(CallArgs::keyword_only, "horizon", sim::EpisodeOptions{}.horizon);
  if (horizon < 1 || horizon > kMaxHorizon)
    throw lang::Error(a.function() + "(): horizon must be 1 to " + std::to_string(kMaxHorizon));
  return static_cast<int>(horizon);
}

experiment::StageContext stage_context(const Interpreter& in) {
  if (stage_worker_state().checking) throw ArgumentsChecked{};  // the costly part starts here
  experiment::StageContext c;
  c.out_dir = in.options().out_dir;
  c.jobs = in.options().jobs > 0 ? in.options().jobs : experiment::default_jobs();
  if (stage_worker_state().jobs > 0) c.jobs = stage_worker_state().jobs;  // in a stage worker
  // Read back after its worker made it (and logged it), or only planned: no stages.csv lines.
  c.log_stages = !stage_worker_state().reading_back && !stage_worker_state().planning;
  c.dry_run = stage_worker_state().planning;
  c.interrupt = &Interpreter::interrupt_requested;
  if (in.options().executor == "slurm") {
    c.slurm = std::make_shared<const experiment::SlurmSettings>(
        experiment::slurm_settings(in.options().slurm));
    const StageWorkerState& worker = stage_worker_state();
    for (const PromisedInput& p : worker.after)  // one made meanwhile has nothing to wait for
      if (!experiment::made(p.stage)) c.slurm_after.push_back(p.job);
    if (!worker.promise_file.empty())
      c.slurm_submitted = [file = worker.promise_file](const experiment::Stage& stage,
                                                       const std::string& job) {
        base::write_file_atomic(file, job + "\n" + experiment::to_spec(stage));
      };
  }
  return c;
}

namespace {

// rollout's tuple argument, which must satisfy the space's constraints.
design::Tuple rollout_tuple(const CallArgs& a, const TaskValue& t) {
  design::Tuple tuple = to_tuple(*t.space, a.get(1, "tuple"), "rollout");
  if (!t.space->valid(tuple))
    throw lang::Error("rollout(): " + t.space->tuple_text(tuple) +
                      " violates the constraints of space " + t.space->name);
  return tuple;
}

// Who acts in a rollout: a trained policy when `trained` is set, else "oracle" or "planner".
struct RolloutPolicy {
  const PolicyValue* trained = nullptr;
  std::string name = "oracle";
};

// policy: "oracle" (scripted waypoints), "planner" (Ipopt) or a trained policy.
RolloutPolicy rollout_policy(Interpreter& in, const CallArgs& a, const TaskValue& t) {
  const Value* pv = a.keyword("policy");
  RolloutPolicy policy;
  if (pv && pv->type() == Type::String)
    policy.name = pv->as<lang::StringObj>()->text;
  else if (pv && !pv->is_nil())
    policy.trained = &policy_arg(a, CallArgs::keyword_only, "policy");
  if (!policy.trained && policy.name != "oracle" && policy.name != "planner")
    throw lang::Error(
        "rollout(): policy must be \"oracle\", \"planner\" or a trained policy, not \"" +
        policy.name + "\"" + lang::suggest(policy.name, {"oracle", "planner"}));
  if (policy.trained) check_vocab(in, *policy.trained, t, "rollout");
  return policy;
}

// perform: a deliberately wrong oracle does these stages while the task's are judged.
sim::Task performed_stages(const CallArgs& a, const sim::Task& judged,
                           const RolloutPolicy& policy) {
  sim::Task performed = judged;
  if (const Value* p = a.keyword("perform"); p && !p->is_nil()) {
    if (policy.trained || policy.name != "oracle")
      throw lang::Error("rollout(): perform: works with policy: \"oracle\" only");
    if (p->type() != Type::List) a.type_error("perform", "a list of stages", *p);
    performed.clear();
    for (const Value& v : p->as<lang::ListObj>()->items) {
      auto* s = v.type() == Type::Native ? dynamic_cast<StageValue*>(v.as<lang::NativeObject>())
                                         : nullptr;
      if (!s) a.type_error("perform", "a list of stages", v);
      performed.push_back(s->stage);
    }
  }
  return performed;
}

// horizon: and video: of a rollout.
sim::EpisodeOptions rollout_options(const CallArgs& a) {
  sim::EpisodeOptions options;
  options.horizon = horizon_arg(a);
  options.video_path = a.get_string(CallArgs::keyword_only, "video", "");
  return options;
}

// Runs the episode with the chosen policy; a renderer is made only when the video or the
// policy needs images.
sim::Outcome run_rollout(Interpreter& in, const TaskValue& t, const design::Tuple& tuple,
                         const sim::Task& judged, const sim::Task& performed,
                         const RolloutPolicy& policy, sim::EpisodeOptions& options, uint64_t seed) {
  std::unique_ptr<sim::Renderer> renderer;
  std::unique_ptr<experiment::Agent> agent;
  if (policy.trained) {
    agent = experiment::policy_agent(*policy.trained->policy);
    agent->reset(0, t.instruction_levels(in, tuple, "rollout"), seed);
    options.render = agent->needs_images();
  }
  if (!options.video_path.empty() || options.render)
    renderer =
        std::make_unique<sim::Renderer>(std::max(t.scene.video.width, t.scene.camera.width),
                                        std::max(t.scene.video.height, t.scene.camera.height));
  sim::Outcome o;
  if (agent) {
    sim::World world(t.scene, seed);
    sim::Controller act = [&](const sim::Observation& obs) {
      return agent->act({0}, {&obs}).at(0);
    };
    o = sim::run_episode(world, judged, act, options, renderer.get());
  } else if (policy.name == "planner") {
    o = planner::run_planned_episode(t.scene, seed, judged, planner::PlannerSettings{}, options,
                                     renderer.get());
  } else {
    o = sim::run_oracle_episode(t.scene, seed, judged, performed, options, renderer.get());
  }
  return o;
}

}  // namespace

void define_task_builtins(Interpreter& in) {
  def(in, "pick(object)", "The stage of grasping an object and lifting it.",
      [](Interpreter&, CallArgs& a) {
        a.expect_count(1, 1);
        return lang::make_native<StageValue>(sim::pick(name_arg(a, 0, "object")));
      });
  def(in, "place(object, receptacle)",
      "The stage of putting a held object into a receptacle and letting go.",
      [](Interpreter&, CallArgs& a) {
        a.expect_count(2, 2);
        return lang::make_native<StageValue>(
            sim::place(name_arg(a, 0, "object"), name_arg(a, 1, "receptacle")));
      });
  def(in, "press(button)", "The stage of pushing a button until its lamp lights.",
      [](Interpreter&, CallArgs& a) {
        a.expect_count(1, 1);
        return lang::make_native<StageValue>(sim::press(name_arg(a, 0, "button")));
      });
  def(in, "task(name: \"\", space: nil, stages: nil, instruction: nil, scene: nil)",
      "A task: a space, the stages a tuple asks for (t => [...]) and what the policy is told (t => "
      "[...]).",
      [](Interpreter& in, CallArgs& a) {
        a.expect_count(0, 0);
        auto t = new TaskValue();
        Value result(t);
        t->name = a.get_string(CallArgs::keyword_only, "name", "task");
        t->space = space_arg(a, CallArgs::keyword_only, "space");
        t->stages_fn = a.get_function(CallArgs::keyword_only, "stages");
        t->instruction_fn = a.get_function(CallArgs::keyword_only, "instruction");
        t->scene = scene_arg(a);
        // Every tuple's stages must name things the scene has: check them all now.
        design::Design all = design::full(*t->space, 100000);
        for (const design::Tuple& tuple : all.rows) {
          sim::Task stages = t->stages(in, tuple, "task");
          try {
            sim::StageTracker(t->scene, stages);
          } catch (const std::invalid_argument& e) {
            throw lang::Error("task(): tuple " + t->space->tuple_text(tuple) + ": " + e.what());
          }
        }
        t->vocab(in);  // the instruction function gives the same number of levels for every tuple
        return result;
      });
  def(in,
      "rollout(T, tuple, policy: \"oracle\", seed: nil, video: nil, horizon: 500, perform: nil)",
      "One simulated episode of a tuple; the outcome has success, stages (with steps), failure, "
      "steps.",
      [](Interpreter& in, CallArgs& a) {
        a.expect_count(2, 2);
        const TaskValue& t = task_arg(a, 0);
        design::Tuple tuple = rollout_tuple(a, t);
        sim::Task judged = t.stages(in, tuple, "rollout");
        RolloutPolicy policy = rollout_policy(in, a, t);
        sim::Task performed = performed_stages(a, judged, policy);
        sim::EpisodeOptions options = rollout_options(a);
        uint64_t seed = seed_of(in, a);
        return guarded("rollout", [&] {
          return outcome_value(judged,
                               run_rollout(in, t, tuple, judged, performed, policy, options, seed));
        });
      });
  def(in, "render(T, tuple, seed: nil, path: \"render.png\")",
      "Saves both cameras of the tuple's starting scene side by side as a PNG; returns the path.",
      [](Interpreter& in, CallArgs& a) {
        a.expect_count(2, 2);
        const TaskValue& t = task_arg(a, 0);
        to_tuple(*t.space, a.get(1, "tuple"), "render");  // checked; the layout comes from the seed
        std::string path = a.get_string(CallArgs::keyword_only, "path", "render.png");
        uint64_t seed = seed_of(in, a);
        return guarded("render", [&] {
          sim::World world(t.scene, seed);
          sim::Renderer renderer(t.scene.video.width, t.scene.video.height);
          sim::save_png(world, renderer, path);
          return lang::make_string(path);
        });
      });
}

}  // namespace tess::runtime
