// `evaluate` in the language: every tuple of a test design rolled out by a trained policy (or
// several, one per training seed, or the scripted oracle), summarised the way the paper reports
// it, cached as JSON under a key of its inputs.
#include "tess/runtime/result_value.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "tess/design/diagnosis.hpp"
#include "tess/design/output.hpp"
#include "tess/experiment/evaluate.hpp"
#include "tess/runtime/cache.hpp"
#include "tess/runtime/cache_lock.hpp"
#include "tess/runtime/design_value.hpp"
#include "tess/runtime/policy_value.hpp"
#include "tess/runtime/task_value.hpp"
#include "tess/sim/oracle.hpp"

namespace tess::runtime {

using lang::CallArgs;
using lang::Interpreter;
using lang::Type;
using lang::Value;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

json number(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }
double number(const json& j) { return j.is_null() ? kNaN : j.get<double>(); }

// The scripted oracle as an evaluation agent: it does the task its instruction names.
class OracleAgent : public experiment::Agent {
 public:
  OracleAgent(sim::SceneSpec scene, std::map<std::vector<int>, sim::Task> tasks)
      : scene_(std::move(scene)), tasks_(std::move(tasks)) {}
  bool needs_images() const override { return false; }
  void reset(int slot, const std::vector<int>& instruction, std::uint64_t) override {
    if (static_cast<int>(oracles_.size()) <= slot) oracles_.resize(slot + 1);
    oracles_[slot] = std::make_unique<sim::Oracle>(scene_, tasks_.at(instruction));
  }
  std::vector<sim::Action> act(const std::vector<int>& slots, const std::vector<const sim::Observation*>& obs) override {
    std::vector<sim::Action> out;
    for (size_t k = 0; k < slots.size(); ++k) out.push_back(oracles_[slots[k]]->act(*obs[k]));
    return out;
  }

 private:
  sim::SceneSpec scene_;
  std::map<std::vector<int>, sim::Task> tasks_;
  std::vector<std::unique_ptr<sim::Oracle>> oracles_;
};

std::pair<double, double> mean_sem(const std::vector<double>& xs) {
  std::vector<double> v;
  for (double x : xs)
    if (std::isfinite(x)) v.push_back(x);
  if (v.empty()) return {kNaN, kNaN};
  double m = 0;
  for (double x : v) m += x;
  m /= v.size();
  if (v.size() < 2) return {m, kNaN};  // one policy: no spread to estimate
  double ss = 0;
  for (double x : v) ss += (x - m) * (x - m);
  return {m, std::sqrt(ss / (v.size() - 1) / v.size())};
}

double pearson(const std::vector<double>& x, const std::vector<double>& y) {
  const size_t n = x.size();
  if (n < 2) return kNaN;
  double mx = 0, my = 0;
  for (size_t i = 0; i < n; ++i) mx += x[i], my += y[i];
  mx /= n, my /= n;
  double sxy = 0, sxx = 0, syy = 0;
  for (size_t i = 0; i < n; ++i) {
    sxy += (x[i] - mx) * (y[i] - my);
    sxx += (x[i] - mx) * (x[i] - mx);
    syy += (y[i] - my) * (y[i] - my);
  }
  return sxx > 0 && syy > 0 ? sxy / std::sqrt(sxx * syy) : kNaN;
}

struct EvalRequest {
  experiment::EvalSpec spec;
  std::vector<const PolicyValue*> policies;  // empty: the oracle
  experiment::AgentOptions agent;            // how a policy's chunks become actions
  ResultData base;                           // task, label, factors, tuples (with seen), budget, trials
  json describe;
};

EvalRequest eval_request(Interpreter& in, const CallArgs& a) {
  EvalRequest r;
  const Value& pv = a.get(0, "policy");
  json policy_keys = json::array();
  if (pv.type() == Type::String && pv.as<lang::StringObj>()->text == "oracle") {
    policy_keys.push_back("oracle");
  } else if (pv.type() == Type::List) {
    for (size_t i = 0; i < pv.as<lang::ListObj>()->items.size(); ++i) {
      const Value& item = pv.as<lang::ListObj>()->items[i];
      auto* p = item.type() == Type::Native ? dynamic_cast<PolicyValue*>(item.as<lang::NativeObject>()) : nullptr;
      if (!p) a.type_error("policy", "a policy, a list of policies or \"oracle\"", item);
      r.policies.push_back(p);
    }
    if (r.policies.empty()) throw lang::Error("evaluate(): the list of policies is empty");
  } else {
    r.policies.push_back(&policy_arg(a, 0, "policy"));
  }
  for (const PolicyValue* p : r.policies) policy_keys.push_back(p->key);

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
  const InstructionVocab& vocab = t.vocab(in);
  for (const PolicyValue* p : r.policies)
    if (p->vocab != vocab.slots)
      throw lang::Error("evaluate(): the policy was trained with other instruction levels than task " + t.name + " gives");

  experiment::EvalSpec& s = r.spec;
  s.scene = t.scene;
  s.trials = static_cast<int>(a.get_int(CallArgs::keyword_only, "trials", 10));
  s.seed = seed_of(in, a);
  s.horizon = static_cast<int>(a.get_int(CallArgs::keyword_only, "horizon", 500));
  s.videos = static_cast<int>(a.get_int(CallArgs::keyword_only, "video", 0));
  s.jobs = jobs_of(in);
  if (s.trials < 1 || s.horizon < 1 || s.videos < 0 || s.videos > s.trials)
    throw lang::Error("evaluate(): trials and horizon must be 1 or more, video 0 to trials");
  experiment::AgentOptions& agent = r.agent;
  agent.execute = static_cast<int>(a.get_int(CallArgs::keyword_only, "execute", agent.execute));
  agent.sample.steps = static_cast<int>(a.get_int(CallArgs::keyword_only, "sample_steps", agent.sample.steps));
  if (const Value* e = a.keyword("ensemble"); e && !e->is_nil()) {
    agent.ensemble = a.get_number(CallArgs::keyword_only, "ensemble", 0);
    if (!(agent.ensemble >= 0) || !std::isfinite(agent.ensemble))
      throw lang::Error("evaluate(): ensemble must be a finite number, 0 or more");
  }
  for (const PolicyValue* p : r.policies)
    if (agent.execute < 1 || agent.execute > p->policy->config.chunk)
      throw lang::Error("evaluate(): execute must be 1 to the policy's chunk (" + std::to_string(p->policy->config.chunk) +
                        "), got " + std::to_string(agent.execute));
  if (agent.sample.steps < 1) throw lang::Error("evaluate(): sample_steps must be 1 or more");

  design::CoverageReport cov = design::coverage(train, test, 2);
  ResultData& b = r.base;
  b.task = t.name;
  b.label = a.get_string(CallArgs::keyword_only, "label", "");
  for (const auto& f : t.space->factors) b.factors.push_back(f.name);
  b.budget = static_cast<int>(train.rows.size());
  b.trials = s.trials;
  json tuples = json::array();
  for (size_t i = 0; i < test.rows.size(); ++i) {
    experiment::EvalTuple et;
    for (size_t f = 0; f < test.rows[i].size(); ++f) et.levels.push_back(t.space->factors[f].levels[test.rows[i][f]].name);
    et.task = t.stages(in, test.rows[i], "evaluate");
    et.instruction = t.instruction_levels(in, test.rows[i], "evaluate");
    et.in_train = train.contains(test.rows[i]);
    TupleSummary ts;
    ts.tuple = et.levels;
    ts.in_train = et.in_train;
    ts.seen = cov.rows[i].seen;
    b.tuples.push_back(ts);
    tuples.push_back({et.levels, et.in_train});
    // Stages by kind ("stage 2: place"): the objects they name differ from tuple to tuple.
    if (i == 0)
      for (size_t k = 0; k < et.task.size(); ++k) {
        const std::string d = sim::describe(et.task[k]);
        b.stage_names.push_back("stage " + std::to_string(k + 1) + ": " + d.substr(0, d.find('(')));
      }
    s.tuples.push_back(std::move(et));
  }
  r.describe = {{"policies", policy_keys}, {"task", t.name}, {"tuples", tuples}, {"trials", s.trials},
                {"seed", s.seed}, {"horizon", s.horizon}, {"videos", s.videos}, {"label", b.label}};
  // Execution settings enter the key only when they differ from the defaults, so results
  // cached before these settings existed keep their keys.
  const experiment::AgentOptions defaults;
  if (agent.execute != defaults.execute) r.describe["execute"] = agent.execute;
  if (agent.sample.steps != defaults.sample.steps) r.describe["sample_steps"] = agent.sample.steps;
  if (agent.ensemble != defaults.ensemble) r.describe["ensemble"] = agent.ensemble;
  return r;
}

// Sums a run's episodes into the result and returns its summary line.
RunSummary add_run(ResultData& r, const experiment::EvalResult& e) {
  for (size_t i = 0; i < e.tuples.size(); ++i) {
    r.tuples[i].episodes += e.tuples[i].episodes;
    r.tuples[i].successes += e.tuples[i].successes;
  }
  r.stage_reached.resize(r.stage_names.size());
  for (const experiment::Episode& ep : e.episodes) {
    int reached = 0;
    for (size_t k = 0; k < ep.outcome.reached.size(); ++k)
      if (ep.outcome.reached[k]) {
        reached = static_cast<int>(k) + 1;
        if (k < r.stage_reached.size()) ++r.stage_reached[k];
      }
    const std::string cls = sim::failure_name(ep.outcome.success ? sim::Failure::none : ep.outcome.failure);
    ++r.failures[cls];
    ++r.flow[std::to_string(reached) + ":" + cls];
    ++r.episodes;
    if (!ep.video.empty()) r.videos.push_back(ep.video);
  }
  return {e.total, e.id, e.ood, e.same_receptacle_rate, e.same_receptacle_id, e.same_receptacle_ood};
}

void finish(ResultData& r) {
  std::vector<double> total, id, ood, same, same_id, same_ood;
  for (const RunSummary& s : r.runs) {
    total.push_back(s.total);
    id.push_back(s.id);
    ood.push_back(s.ood);
    same.push_back(s.same_receptacle);
    same_id.push_back(s.same_receptacle_id);
    same_ood.push_back(s.same_receptacle_ood);
  }
  std::tie(r.total, r.total_sem) = mean_sem(total);
  std::tie(r.id, r.id_sem) = mean_sem(id);
  std::tie(r.ood, r.ood_sem) = mean_sem(ood);
  r.same_receptacle = mean_sem(same).first;
  r.same_receptacle_id = mean_sem(same_id).first;
  r.same_receptacle_ood = mean_sem(same_ood).first;
  std::vector<double> seen, success;
  for (const TupleSummary& t : r.tuples)
    if (!t.in_train) {
      seen.push_back(t.seen);
      success.push_back(t.success());
    }
  r.seen_correlation = pearson(seen, success);
}

ResultData run_evaluation(Interpreter& in, EvalRequest& r) {
  const std::string key = cache_key(r.describe.dump());
  const fs::path path = cache_dir(in) / ("result-" + key + ".json");
  const StageTimer timer(in, "evaluate", path);
  const auto lock = lock_unless_made(path, "evaluate", [&] { return fs::exists(path); });
  if (!lock) {
    std::ifstream file(path);
    std::stringstream text;
    text << file.rdbuf();
    ResultData cached = result_from_json(text.str(), path.string());
    timer.cached();
    return cached;
  }
  lock->remove_temporaries(path);
  r.spec.video_dir = (fs::path(in.options().out_dir) / "videos" / key).string();
  lock->remove_temporaries_in(r.spec.video_dir);  // videos a killed run was writing
  if (r.spec.videos > 0) fs::create_directories(r.spec.video_dir);
  ResultData out = r.base;
  if (r.policies.empty()) {
    std::map<std::vector<int>, sim::Task> tasks;
    for (const auto& t : r.spec.tuples) tasks[t.instruction] = t.task;
    auto make = [&] { return std::unique_ptr<experiment::Agent>(new OracleAgent(r.spec.scene, tasks)); };
    out.runs.push_back(add_run(out, experiment::evaluate(make, r.spec)));
  }
  for (const PolicyValue* p : r.policies) {
    auto make = [p, &r] { return experiment::policy_agent(*p->policy, r.agent); };
    out.runs.push_back(add_run(out, experiment::evaluate(make, r.spec)));
  }
  finish(out);
  design::write_text_file(path.string(), to_json(out) + "\n");
  timer.made(static_cast<long>(out.runs.size() * r.spec.tuples.size()) * r.spec.trials, "episodes");
  return out;
}

Value number_value(double x) { return std::isfinite(x) ? Value::number(x) : Value(); }

std::string percent(double x) {
  if (!std::isfinite(x)) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f%%", x);
  return buf;
}

}  // namespace

std::string to_json(const ResultData& r) {
  json tuples = json::array(), runs = json::array();
  for (const TupleSummary& t : r.tuples)
    tuples.push_back({{"tuple", t.tuple}, {"in_train", t.in_train}, {"seen", t.seen}, {"episodes", t.episodes},
                      {"successes", t.successes}});
  for (const RunSummary& s : r.runs)
    runs.push_back({{"total", number(s.total)}, {"id", number(s.id)}, {"ood", number(s.ood)},
                    {"same_receptacle", number(s.same_receptacle)}, {"same_receptacle_id", number(s.same_receptacle_id)},
                    {"same_receptacle_ood", number(s.same_receptacle_ood)}});
  json j{{"format", "tessera-result-1"},
         {"task", r.task},
         {"label", r.label},
         {"factors", r.factors},
         {"stage_names", r.stage_names},
         {"budget", r.budget},
         {"trials", r.trials},
         {"runs", runs},
         {"total", number(r.total)},
         {"id", number(r.id)},
         {"ood", number(r.ood)},
         {"same_receptacle", number(r.same_receptacle)},
         {"same_receptacle_id", number(r.same_receptacle_id)},
         {"same_receptacle_ood", number(r.same_receptacle_ood)},
         {"total_sem", number(r.total_sem)},
         {"id_sem", number(r.id_sem)},
         {"ood_sem", number(r.ood_sem)},
         {"tuples", tuples},
         {"stage_reached", r.stage_reached},
         {"failures", r.failures},
         {"flow", r.flow},
         {"episodes", r.episodes},
         {"seen_correlation", number(r.seen_correlation)},
         {"videos", r.videos}};
  return j.dump(1);
}

ResultData result_from_json(const std::string& text, const std::string& path) {
  try {
    json j = json::parse(text);
    if (j.at("format") != "tessera-result-1") throw std::runtime_error("not a tessera result");
    ResultData r;
    r.task = j.at("task");
    r.label = j.at("label");
    r.factors = j.at("factors").get<std::vector<std::string>>();
    r.stage_names = j.at("stage_names").get<std::vector<std::string>>();
    r.budget = j.at("budget");
    r.trials = j.at("trials");
    for (const json& s : j.at("runs"))
      r.runs.push_back({number(s.at("total")), number(s.at("id")), number(s.at("ood")), number(s.at("same_receptacle")),
                        number(s.at("same_receptacle_id")), number(s.at("same_receptacle_ood"))});
    for (const json& t : j.at("tuples"))
      r.tuples.push_back({t.at("tuple").get<std::vector<std::string>>(), t.at("in_train"), t.at("seen"),
                          t.at("episodes"), t.at("successes")});
    r.stage_reached = j.at("stage_reached").get<std::vector<int>>();
    r.failures = j.at("failures").get<std::map<std::string, int>>();
    r.flow = j.at("flow").get<std::map<std::string, int>>();
    r.episodes = j.at("episodes");
    r.videos = j.at("videos").get<std::vector<std::string>>();
    finish(r);  // the summary (means, standard errors, seen-pair correlation) follows from runs and tuples
    return r;
  } catch (const std::exception& e) {
    throw std::runtime_error("result '" + path + "': " + e.what());
  }
}

std::string ResultValue::repr() const {
  const ResultData& r = data;
  std::ostringstream out;
  out << "result " << (r.label.empty() ? r.task : r.label) << ": " << r.tuples.size() << " tuples x " << r.trials
      << " trials";
  if (r.runs.size() > 1) out << " x " << r.runs.size() << " policies";
  out << ", budget " << r.budget << "\n  total " << percent(r.total) << "  ID " << percent(r.id) << "  OOD "
      << percent(r.ood);
  if (r.runs.size() > 1) out << "  (sem " << percent(r.total_sem) << " / " << percent(r.id_sem) << " / " << percent(r.ood_sem) << ")";
  out << "\n  failures:";
  for (const auto& [cls, n] : r.failures) out << " " << cls << " " << n;
  return out.str();
}

std::vector<std::string> ResultValue::field_names() const {
  return {"total", "id", "ood", "total_sem", "id_sem", "ood_sem", "runs", "id_tuples", "ood_tuples", "per_tuple",
          "per_stage", "failures", "same_receptacle", "same_receptacle_id", "same_receptacle_ood", "seen_correlation", "budget", "episodes", "videos", "label", "task"};
}

bool ResultValue::get_field(const std::string& name, Value& out) const {
  const ResultData& r = data;
  auto tuple_list = [&](bool in_train) {
    std::vector<Value> items;
    for (const TupleSummary& t : r.tuples)
      if (t.in_train == in_train) items.push_back(string_list(t.tuple));
    return lang::make_list(std::move(items));
  };
  if (name == "total") out = number_value(r.total);
  else if (name == "id") out = number_value(r.id);
  else if (name == "ood") out = number_value(r.ood);
  else if (name == "total_sem") out = number_value(r.total_sem);
  else if (name == "id_sem") out = number_value(r.id_sem);
  else if (name == "ood_sem") out = number_value(r.ood_sem);
  else if (name == "same_receptacle") out = number_value(r.same_receptacle);
  else if (name == "same_receptacle_id") out = number_value(r.same_receptacle_id);
  else if (name == "same_receptacle_ood") out = number_value(r.same_receptacle_ood);
  else if (name == "seen_correlation") out = number_value(r.seen_correlation);
  else if (name == "budget") out = Value::integer(r.budget);
  else if (name == "episodes") out = Value::integer(r.episodes);
  else if (name == "label") out = lang::make_string(r.label);
  else if (name == "task") out = lang::make_string(r.task);
  else if (name == "videos") out = string_list(r.videos);
  else if (name == "id_tuples") out = tuple_list(true);
  else if (name == "ood_tuples") out = tuple_list(false);
  else if (name == "runs") {
    std::vector<Value> items;
    for (const RunSummary& s : r.runs) {
      Value rec = lang::make_record();
      rec.as<lang::RecordObj>()->set("total", number_value(s.total));
      rec.as<lang::RecordObj>()->set("id", number_value(s.id));
      rec.as<lang::RecordObj>()->set("ood", number_value(s.ood));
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
      rec.as<lang::RecordObj>()->set("reached", Value::number(r.episodes ? 100.0 * r.stage_reached[k] / r.episodes : 0.0));
      items.push_back(rec);
    }
    out = lang::make_list(std::move(items));
  } else if (name == "failures") {
    out = lang::make_record();
    for (const auto& [cls, n] : r.failures) out.as<lang::RecordObj>()->set(cls, Value::integer(n));
  } else {
    return false;
  }
  return true;
}

void define_result_builtins(Interpreter& in) {
  in.define("experiments",
            "evaluate(policy, T, D, train: nil, trials: 10, seed: nil, horizon: 500, video: 0, label: \"\", "
            "execute: 8, sample_steps: 10, ensemble: nil)",
            "Rolls out every tuple of D trials times (in worker processes); the result has total, id, ood, "
            "per_tuple, per_stage, failures, same_receptacle, seen_correlation (cached). A policy runs `execute` "
            "actions of each chunk; ensemble: k samples a chunk every step and averages them (ACT).",
            [](Interpreter& in, CallArgs& a) {
              a.expect_count(3, 3);
              EvalRequest r = eval_request(in, a);
              return lang::make_native<ResultValue>(guarded("evaluate", [&] { return run_evaluation(in, r); }));
            });
}

}  // namespace tess::runtime
