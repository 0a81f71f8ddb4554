// `evaluate` in the language: its arguments become the evaluate stage (experiment/evaluation.hpp),
// whose result is wrapped as a script value.
#include "tess/runtime/result_value.hpp"

#include <cmath>
#include <sstream>

#include "tess/design/diagnosis.hpp"
#include "tess/experiment/evaluation.hpp"
#include "tess/runtime/design_value.hpp"
#include "tess/runtime/policy_value.hpp"
#include "tess/runtime/task_value.hpp"

namespace tess::runtime {

using lang::CallArgs;
using lang::Interpreter;
using lang::Type;
using lang::Value;

namespace {

// The policies evaluate() was given: none for "oracle".
std::vector<const PolicyValue*> policies_arg(const CallArgs& a) {
  std::vector<const PolicyValue*> policies;
  const Value& pv = a.get(0, "policy");
  if (pv.type() == Type::String && pv.as<lang::StringObj>()->text == "oracle") {
  } else if (pv.type() == Type::List) {
    for (size_t i = 0; i < pv.as<lang::ListObj>()->items.size(); ++i) {
      const Value& item = pv.as<lang::ListObj>()->items[i];
      auto* p = item.type() == Type::Native
                    ? dynamic_cast<PolicyValue*>(item.as<lang::NativeObject>())
                    : nullptr;
      if (!p) a.type_error("policy", "a policy, a list of policies or \"oracle\"", item);
      policies.push_back(p);
    }
    if (policies.empty()) throw lang::Error("evaluate(): the list of policies is empty");
  } else {
    policies.push_back(&policy_arg(a, 0, "policy"));
  }
  return policies;
}

experiment::Evaluation eval_request(Interpreter& in, const CallArgs& a) {
  experiment::Evaluation r;
  const std::vector<const PolicyValue*> policies = policies_arg(a);
  for (const PolicyValue* p : policies)
    r.policies.push_back({p->path, p->key, p->promised ? nullptr : p->policy});

  const TaskValue& t = task_arg(a, 1);
  const design::Design& test = design_arg(a, 2, "D");
  design::check_same_space(design::Design{t.space, {}, {}}, test, "evaluate(T, D)");
  if (test.rows.empty()) throw lang::Error("evaluate(): the test design has no tuples");
  const Value* train_v = a.keyword("train");
  design::Design train{t.space, {}, {}};
  if (train_v && !train_v->is_nil()) {
    train = design_arg(a, CallArgs::keyword_only, "train");
    design::check_same_space(test, train, "evaluate(train:)");
  }
  for (const PolicyValue* p : policies) check_vocab(in, *p, t, "evaluate");

  experiment::EvalSpec& s = r.spec;
  s.scene = t.scene;
  s.trials = static_cast<int>(a.get_int(CallArgs::keyword_only, "trials", 10));
  s.seed = seed_of(in, a);
  s.horizon = horizon_arg(a);
  s.videos = static_cast<int>(a.get_int(CallArgs::keyword_only, "video", 0));
  if (s.trials < 1 || s.videos < 0 || s.videos > s.trials)
    throw lang::Error("evaluate(): trials must be 1 or more, video 0 to trials");
  experiment::AgentOptions& agent = r.agent;
  agent.execute = static_cast<int>(a.get_int(CallArgs::keyword_only, "execute", agent.execute));
  agent.sample.steps =
      static_cast<int>(a.get_int(CallArgs::keyword_only, "sample_steps", agent.sample.steps));
  agent.sample.guidance = a.get_number(CallArgs::keyword_only, "guidance", agent.sample.guidance);
  if (!(agent.sample.guidance >= 0) || !std::isfinite(agent.sample.guidance))
    throw lang::Error("evaluate(): guidance must be a finite number, 0 or more (1 is none)");
  if (const Value* e = a.keyword("ensemble"); e && !e->is_nil()) {
    agent.ensemble = a.get_number(CallArgs::keyword_only, "ensemble", 0);
    if (!(agent.ensemble >= 0) || !std::isfinite(agent.ensemble))
      throw lang::Error("evaluate(): ensemble must be a finite number, 0 or more");
  }
  agent.obs_noise = a.get_number(CallArgs::keyword_only, "obs_noise", 0);
  agent.obs_jitter = a.get_number(CallArgs::keyword_only, "obs_jitter", 0);
  if (!(agent.obs_noise >= 0) || !(agent.obs_jitter >= 0) || !std::isfinite(agent.obs_noise) ||
      !std::isfinite(agent.obs_jitter))
    throw lang::Error("evaluate(): obs_noise and obs_jitter are metres, finite, 0 or more");
  for (const PolicyValue* p : policies) {
    if (agent.execute < 1 || agent.execute > p->policy->config.chunk)
      throw lang::Error("evaluate(): execute must be 1 to the policy's chunk (" +
                        std::to_string(p->policy->config.chunk) + "), got " +
                        std::to_string(agent.execute));
    // A policy still being trained elsewhere has no encoder yet; its agent checks this again.
    if ((agent.obs_noise > 0 || agent.obs_jitter > 0) && p->policy->encoder)
      throw lang::Error(
          "evaluate(): obs_noise and obs_jitter move the entities' positions, and this policy "
          "reads random patch features (obs: \"rgb\", encoder: \"random\"); use a state or "
          "pose-encoder policy");
  }
  if (agent.sample.steps < 1) throw lang::Error("evaluate(): sample_steps must be 1 or more");

  design::CoverageReport cov = design::coverage(train, test, 2);
  experiment::ResultData& b = r.base;
  b.task = t.name;
  b.label = a.get_string(CallArgs::keyword_only, "label", "");
  for (const auto& f : t.space->factors) b.factors.push_back(f.name);
  b.budget = static_cast<int>(train.rows.size());
  b.trials = s.trials;
  for (size_t i = 0; i < test.rows.size(); ++i) {
    experiment::EvalTuple et;
    for (size_t f = 0; f < test.rows[i].size(); ++f)
      et.levels.push_back(t.space->factors[f].levels[test.rows[i][f]].name);
    et.task = t.stages(in, test.rows[i], "evaluate");
    et.instruction = t.instruction_levels(in, test.rows[i], "evaluate");
    et.in_train = train.contains(test.rows[i]);
    experiment::TupleSummary ts;
    ts.tuple = et.levels;
    ts.in_train = et.in_train;
    ts.seen = cov.rows[i].seen;
    b.tuples.push_back(ts);
    // Stages by kind ("stage 2: place"): the objects they name differ from tuple to tuple.
    if (i == 0)
      for (size_t k = 0; k < et.task.size(); ++k) {
        const std::string d = sim::describe(et.task[k]);
        b.stage_names.push_back("stage " + std::to_string(k + 1) + ": " + d.substr(0, d.find('(')));
      }
    s.tuples.push_back(std::move(et));
  }
  return r;
}

Value number_value(double x) { return std::isfinite(x) ? Value::number(x) : Value(); }

// Episodes by failure class as a record.
Value failure_record(const std::map<std::string, int>& failures) {
  Value out = lang::make_record();
  for (const auto& [cls, n] : failures) out.as<lang::RecordObj>()->set(cls, Value::integer(n));
  return out;
}

std::string percent(double x) {
  if (!std::isfinite(x)) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f%%", x);
  return buf;
}

}  // namespace

std::string ResultValue::repr() const {
  const ResultData& r = data;
  std::ostringstream out;
  out << "result " << (r.label.empty() ? r.task : r.label) << ": " << r.tuples.size()
      << " tuples x " << r.trials << " trials";
  if (r.runs.size() > 1) out << " x " << r.runs.size() << " policies";
  out << ", budget " << r.budget << "\n  total " << percent(r.total) << "  ID " << percent(r.id)
      << "  OOD " << percent(r.ood);
  if (r.runs.size() > 1)
    out << "  (sem " << percent(r.total_sem) << " / " << percent(r.id_sem) << " / "
        << percent(r.ood_sem) << ")";
  out << "\n  failures:";
  for (const auto& [cls, n] : r.failures) out << " " << cls << " " << n;
  return out.str();
}

// The summary numbers come from experiment::kResultNumbers; these are the other fields.
const std::vector<std::string> kOtherFields = {"runs",      "id_tuples", "ood_tuples", "per_tuple",
                                               "per_stage", "failures",  "budget",     "episodes",
                                               "videos",    "label",     "task"};

std::vector<std::string> ResultValue::field_names() const {
  std::vector<std::string> names;
  for (const experiment::ResultNumber& f : experiment::kResultNumbers) names.push_back(f.name);
  names.insert(names.end(), kOtherFields.begin(), kOtherFields.end());
  return names;
}

bool ResultValue::get_field(const std::string& name, Value& out) const {
  const ResultData& r = data;
  auto tuple_list = [&](bool in_train) {
    std::vector<Value> items;
    for (const TupleSummary& t : r.tuples)
      if (t.in_train == in_train) items.push_back(string_list(t.tuple));
    return lang::make_list(std::move(items));
  };
  for (const experiment::ResultNumber& f : experiment::kResultNumbers)
    if (name == f.name) {
      out = number_value(r.*f.member);
      return true;
    }
  if (name == "budget")
    out = Value::integer(r.budget);
  else if (name == "episodes")
    out = Value::integer(r.episodes);
  else if (name == "label")
    out = lang::make_string(r.label);
  else if (name == "task")
    out = lang::make_string(r.task);
  else if (name == "videos")
    out = string_list(r.videos);
  else if (name == "id_tuples")
    out = tuple_list(true);
  else if (name == "ood_tuples")
    out = tuple_list(false);
  else if (name == "runs") {
    std::vector<Value> items;
    for (const RunSummary& s : r.runs) {
      Value rec = lang::make_record();
      rec.as<lang::RecordObj>()->set("total", number_value(s.total));
      rec.as<lang::RecordObj>()->set("id", number_value(s.id));
      rec.as<lang::RecordObj>()->set("ood", number_value(s.ood));
      rec.as<lang::RecordObj>()->set("failures",  // nil: not recorded
                                     s.failures.empty() ? Value() : failure_record(s.failures));
      items.push_back(rec);
    }
    out = lang::make_list(std::move(items));
  } else if (name == "per_tuple") {
    std::vector<Value> items;
    for (const TupleSummary& t : r.tuples) {
      Value rec = lang::make_record();
      auto* x = rec.as<lang::RecordObj>();
      x->set("tuple", string_list(t.tuple));
      x->set("in_train", Value::boolean(t.in_train));
      x->set("seen", Value::integer(t.seen));
      x->set("success", Value::number(t.success()));
      x->set("episodes", Value::integer(t.episodes));
      items.push_back(rec);
    }
    out = lang::make_list(std::move(items));
  } else if (name == "per_stage") {
    std::vector<Value> items;
    for (size_t k = 0; k < r.stage_names.size(); ++k) {
      Value rec = lang::make_record();
      rec.as<lang::RecordObj>()->set("stage", lang::make_string(r.stage_names[k]));
      rec.as<lang::RecordObj>()->set(
          "reached", Value::number(r.episodes ? 100.0 * r.stage_reached[k] / r.episodes : 0.0));
      items.push_back(rec);
    }
    out = lang::make_list(std::move(items));
  } else if (name == "failures") {
    out = failure_record(r.failures);
  } else {
    return false;
  }
  return true;
}

void define_result_builtins(Interpreter& in, const std::shared_ptr<StageCalls>& calls) {
  define_stage_builtin(
      in, calls, "experiments",
      "evaluate(policy, T, D, train: nil, trials: 10, seed: nil, horizon: 500, video: 0, label: "
      "\"\", "
      "execute: 8, sample_steps: 10, guidance: 1, ensemble: nil, obs_noise: 0, obs_jitter: 0)",
      "Rolls out every tuple of D trials times (in worker processes); the result has total, id, "
      "ood, "
      "per_tuple, per_stage, failures, runs (per policy), same_receptacle, seen_correlation "
      "(cached). A policy runs "
      "`execute` "
      "actions of each chunk; ensemble: k samples a chunk every step and averages them (ACT). "
      "obs_noise: m reads each entity's position m metres off (one offset per episode), "
      "obs_jitter: m adds fresh noise at each chunk: how accurate must perception be? "
      "guidance: w pushes each sampled chunk away from its mean over each slot's levels by w - 1 "
      "(classifier-free guidance without a null instruction; every w above 1 lowered every Q1 "
      "policy tried, docs/results/seed_sweep.md)",
      [](Interpreter& in, CallArgs& a) {
        a.expect_count(3, 3);
        experiment::Evaluation r = eval_request(in, a);
        return lang::make_native<ResultValue>(guarded("evaluate", [&] {
          return experiment::evaluation_result(stage_context(in), std::move(r));
        }));
      },
      {.takes_promises = true});
}

}  // namespace tess::runtime
