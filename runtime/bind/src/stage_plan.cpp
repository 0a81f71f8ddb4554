// `tessera plan`: stage calls recorded instead of run, their cost estimated (see stage_plan.hpp).
#include "tess/runtime/stage_plan.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>

#include "tess/experiment/cache.hpp"
#include "tess/experiment/training.hpp"
#include "tess/experiment/workers.hpp"
#include "tess/runtime/design_value.hpp"
#include "tess/runtime/policy_value.hpp"
#include "tess/runtime/stage_jobs.hpp"

namespace tess::runtime {

using lang::CallArgs;
using lang::Interpreter;
using lang::Value;
namespace fs = std::filesystem;

namespace {

struct PlannedStage {
  int call = 0;      // the script's stage call that makes it, from 1
  std::string what;  // "train_policy() at q1.tess:31:5"
  std::string kind;  // demos, pretrain, train, finetune, evaluate
  long items = 0;
  std::string unit;
  int cores = 1;
  std::vector<size_t> needs;  // the planned stages it reads
  bool cached = false;
};

// What a call that is not made gives: every field nil but its label, no items.
class PlannedValue : public lang::NativeObject {
 public:
  PlannedValue(size_t stage, std::string what, std::string label)
      : stage_(stage), what_(std::move(what)), label_(std::move(label)) {}
  std::string type_name() const override { return "planned value"; }
  std::string repr() const override { return "<" + what_ + ": planned, not made>"; }
  bool get_field(const std::string& name, Value& out) const override {
    out = name == "label" && !label_.empty() ? lang::make_string(label_) : Value();
    return true;
  }
  bool length(int64_t& out) const override {
    out = 0;
    return true;
  }
  size_t stage() const { return stage_; }

 private:
  size_t stage_;
  std::string what_, label_;
};

const PlannedValue* planned(const Value& v) {
  return v.type() == lang::Type::Native
             ? dynamic_cast<const PlannedValue*>(v.as<lang::NativeObject>())
             : nullptr;
}

int64_t keyword_int(const CallArgs& a, const char* name, int64_t fallback) {
  const Value* v = a.keyword(name);
  return v && v->is_int() ? v->as_int() : fallback;
}

void set_keyword(CallArgs& a, const std::string& name, Value v) {
  for (auto& kv : a.keywords())
    if (kv.first == name) {
      kv.second = std::move(v);
      return;
    }
  a.keywords().emplace_back(name, std::move(v));
}

std::string keyword_string(const CallArgs& a, const char* name, const std::string& fallback) {
  const Value* v = a.keyword(name);
  return v && v->type() == lang::Type::String ? lang::str(*v) : fallback;
}

double keyword_number(const CallArgs& a, const char* name, double fallback) {
  const Value* v = a.keyword(name);
  return v && v->is_number() ? v->as_number() : fallback;
}

// The call's own stage kind, as its stages.csv lines name it (train_policy's by what its steps
// run: experiment::timed_kind).
std::string kind_of(const std::string& builtin, const CallArgs& a) {
  if (builtin != "train_policy") return builtin;  // demos, finetune, evaluate
  return experiment::timed_kind(false, keyword_string(a, "obs", "state"),
                                keyword_number(a, "encoder_lr", 0.0));
}

bool trains(const std::string& kind) { return kind.rfind("train", 0) == 0 || kind == "finetune"; }

struct Rate {
  double cpu_seconds = 0;
  long items = 0;
  double per_item() const { return items > 0 ? cpu_seconds / static_cast<double>(items) : 0; }
};

// The comma-separated cells of a CSV line (tessera's own files: no quoting).
std::vector<std::string> cells(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream in(line);
  for (std::string c; std::getline(in, c, ',');) out.push_back(c);
  return out;
}

// The made stages of a stages.csv, by kind ("cores" is 1 in files older than that column).
std::map<std::string, Rate> rates_of(const fs::path& csv) {
  std::map<std::string, Rate> out;
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    const std::vector<std::string> f = cells(line);
    if (f.size() < 6 || f[2] != "made") continue;
    const long items = std::atol(f[3].c_str());
    const double cores = f.size() > 6 ? std::max(1, std::atoi(f[6].c_str())) : 1;
    if (items <= 0) continue;
    out[f[0]].cpu_seconds += std::atof(f[5].c_str()) * cores;
    out[f[0]].items += items;
  }
  return out;
}

std::string hours(double seconds) {
  char buf[32];
  if (seconds < 60)
    std::snprintf(buf, sizeof buf, "%.0f s", seconds);
  else if (seconds < 3600)
    std::snprintf(buf, sizeof buf, "%.1f min", seconds / 60);
  else
    std::snprintf(buf, sizeof buf, "%.1f h", seconds / 3600);
  return buf;
}

}  // namespace

class StagePlan {
 public:
  explicit StagePlan(Interpreter& in) : in_(in) {
    calibrating_ = in.options().executor == "calibrate";
    printed_ = calibrating_;  // a calibration prints no plan
    out_dir_ = in.options().out_dir;
    cores_ = in.options().plan_cores;
    if (cores_.empty()) cores_.push_back(experiment::default_jobs());
  }
  ~StagePlan() {
    if (!printed_) print();
  }

  Value call(Interpreter& in, CallArgs& args, const lang::NativeFn& fn) {
    const int call = ++calls_;
    const std::string name = args.function();
    const std::string what = name + "() at " + in.call_site();
    std::vector<size_t> needs;
    auto visit = [&](const Value& v) {
      if (const PlannedValue* p = planned(v)) needs.push_back(p->stage());
      if (v.type() == lang::Type::List)
        for (const Value& item : v.as<lang::ListObj>()->items)
          if (const PlannedValue* p = planned(item)) needs.push_back(p->stage());
    };
    for (const Value& v : args.positional()) visit(v);
    for (const auto& kv : args.keywords()) visit(kv.second);
    // A calibration runs every call until two evaluations have run (so that it rates what they
    // read), then the first two calls of each builtin: the others take the mean rate of their
    // kind.
    if (calibrating_ && needs.empty() && (calibrated_["evaluate"] < 2 || calibrated_[name] < 2)) {
      ++calibrated_[name];
      return calibrate(in, call, args, fn);
    }
    const Value* label = args.keyword("label");
    const std::string label_text =
        label && label->type() == lang::Type::String ? lang::str(*label) : "";
    if (calibrating_) return lang::make_native<PlannedValue>(0, what, label_text);
    auto planned_value = [&] {
      return lang::make_native<PlannedValue>(stages_.size() - 1, what, label_text);
    };
    if (!needs.empty()) {  // its inputs are not made: its size comes from its arguments
      add_from_arguments(call, what, name, args, needs);
      return planned_value();
    }
    StageWorkerState& state = stage_worker_state();
    state.planning = true;
    try {
      CallArgs copy = args;
      Value v = fn(in, copy);
      state.planning = false;
      stages_.push_back({call, what, kind_of(name, args), 0, "", 1, {}, true});
      return v;
    } catch (const experiment::StageNotMade& s) {
      state.planning = false;
      if (s.kind != "pretrain") {
        stages_.push_back({call, what, s.kind, s.items, s.unit, s.cores, {}, false});
        return planned_value();
      }
      // A training run whose encoder is to be pretrained first, once for every run that shares
      // it: the run itself comes after.
      auto [it, fresh] = encoders_.emplace(s.output, stages_.size());
      if (fresh) stages_.push_back({call, what, s.kind, s.items, s.unit, s.cores, {}, false});
      add_from_arguments(call, what, name, args, {it->second});
      return planned_value();
    } catch (...) {
      state.planning = false;
      throw;
    }
  }

  void print() {
    printed_ = true;
    std::ostream& out = std::cout;
    const auto measured = rates_of(fs::path(out_dir_) / "stages.csv");
    std::map<int, std::map<std::string, Rate>> calibrated = calibration();
    std::map<std::string, Rate> calibrated_kinds;  // the calls not calibrated take these
    for (const auto& [call, kinds] : calibrated)
      for (const auto& [kind, r] : kinds) {
        calibrated_kinds[kind].cpu_seconds += r.cpu_seconds;
        calibrated_kinds[kind].items += r.items;
      }
    auto rate = [&](const PlannedStage& s) -> double {
      auto c = calibrated.find(s.call);
      if (c != calibrated.end() && c->second.count(s.kind)) return c->second[s.kind].per_item();
      using Rates = std::map<std::string, Rate>;
      for (const Rates* by_kind :
           std::initializer_list<const Rates*>{&calibrated_kinds, &measured}) {
        auto m = by_kind->find(s.kind);
        // A finetune's step is a training step's; a frozen camera policy's too, once the
        // encoder's features are computed. An end-to-end step has no stand-in.
        if (m == by_kind->end() && (s.kind == "finetune" || s.kind == "train_rgb"))
          m = by_kind->find("train");
        if (m != by_kind->end()) return m->second.per_item();
      }
      return -1.0;
    };
    out << "stages (" << calls_ << " calls):\n";
    std::map<std::string, std::array<long, 3>> by_kind;  // planned, cached, items
    std::map<std::string, double> cpu_by_kind;
    std::map<std::string, bool> rated;  // every stage of the kind has a rate
    std::map<std::string, std::string> unit_of;
    bool unknown = false;
    std::vector<double> cpu(stages_.size(), 0);
    for (size_t i = 0; i < stages_.size(); ++i) {
      const PlannedStage& s = stages_[i];
      auto& k = by_kind[s.kind];
      if (s.cached) {
        ++k[1];
        continue;
      }
      ++k[0];
      k[2] += s.items;
      unit_of[s.kind] = s.unit;
      const double r = rate(s);
      if (r < 0) unknown = true;
      rated.emplace(s.kind, true).first->second &= r >= 0;
      cpu[i] = std::max(0.0, r) * static_cast<double>(s.items);
      cpu_by_kind[s.kind] += cpu[i];
      out << "  #" << (i + 1) << " " << s.kind << " " << s.items << " " << s.unit;
      if (!s.needs.empty()) {
        out << ", needs";
        for (size_t n : s.needs) out << " #" << (n + 1);
      }
      out << " (" << s.what << ")";
      if (r >= 0) out << ", " << hours(cpu[i]) << " CPU";
      out << "\n";
    }
    out << "\nkind       planned  cached  items              CPU time\n";
    double total = 0;
    for (const auto& [kind, k] : by_kind) {
      char line[160];
      std::snprintf(line, sizeof line, "%-10s %7ld %7ld  %-18s %s\n", kind.c_str(), k[0], k[1],
                    k[0] ? (std::to_string(k[2]) + " " + unit_of[kind]).c_str() : "-",
                    !k[0]         ? "-"
                    : rated[kind] ? hours(cpu_by_kind[kind]).c_str()
                                  : "no rate");
      out << line;
      total += cpu_by_kind[kind];
    }
    const char* least = unknown ? "at least " : "";  // the stages with no rate count 0
    out << "\nCPU time: " << least << hours(total) << " (" << std::fixed;
    out.precision(1);
    out << total / 3600 << " CPU-hours)\n";
    for (int n : cores_)
      out << "wall time on " << n << " cores: " << least << hours(wall(cpu, n)) << "\n";
    out << "rates (CPU-seconds per item): ";
    if (!calibrated.empty())
      out << "calibrated per call in "
          << (fs::path(out_dir_) / "calibration" / "rates.csv").string() << "; ";
    if (measured.empty())
      out << "no made stages in " << (fs::path(out_dir_) / "stages.csv").string();
    out.unsetf(std::ios::fixed);
    out.precision(3);
    for (const auto& [kind, r] : measured) out << kind << " " << r.per_item() << " ";
    out << "\n";
    if (unknown)
      out << "some stages have no rate: run `tessera plan FILE --calibrate` (or the script) "
             "with this --out first\n";
    out.unsetf(std::ios::fixed);
  }

 private:
  void add_from_arguments(int call, const std::string& what, const std::string& name,
                          const CallArgs& a, std::vector<size_t> needs) {
    PlannedStage s{call, what, kind_of(name, a), 0, "", 1, std::move(needs), false};
    if (name == "train_policy" &&
        pretrains_pose_encoder(keyword_string(a, "obs", "state"),
                               keyword_string(a, "encoder", "pose")) &&
        !s.needs.empty() && stages_[s.needs.front()].kind != "pretrain") {
      // Camera policies read a pose encoder pretrained on their dataset's frames first; the
      // training runs of one dataset share it.
      experiment::PosePretraining p = pose_pretraining_settings(a);
      p.data_key = "planned stage " + std::to_string(s.needs.front());
      auto [it, fresh] = encoders_.emplace(experiment::describe(p), stages_.size());
      if (fresh) stages_.push_back({call, what, "pretrain", p.steps, "steps", 1, s.needs, false});
      s.needs.push_back(it->second);
    }
    if (name == "train_policy" || name == "finetune") {
      s.items = keyword_int(a, "steps", name == "finetune" ? 1000 : 2000);
      s.unit = "steps";
      s.cores = static_cast<int>(keyword_int(a, "threads", 1));
    } else if (name == "evaluate") {
      int64_t tuples = 0;
      if (a.size() > 2 && a[2].type() == lang::Type::Native)
        a[2].as<lang::NativeObject>()->length(tuples);
      const int64_t policies = a.size() > 0 && a[0].type() == lang::Type::List
                                   ? static_cast<int64_t>(a[0].as<lang::ListObj>()->items.size())
                                   : 1;
      s.items = policies * tuples * keyword_int(a, "trials", 10);
      s.unit = "episodes";
      s.cores = in_.options().jobs > 0 ? in_.options().jobs : 1;
    }
    stages_.push_back(std::move(s));
  }

  // The wall time on n cores of the stages not made, in call order as cores free up: a training
  // run takes its threads (at most n), demos and evaluations spread over what is free.
  double wall(const std::vector<double>& cpu, int n) const {
    std::vector<double> end(stages_.size(), -1);
    std::vector<std::pair<double, int>> running;  // (end, cores)
    double now = 0;
    int free = n;
    size_t next = 0;
    std::vector<bool> started(stages_.size(), false);
    for (size_t done = 0; done < stages_.size();) {
      bool progressed = false;
      for (size_t i = next; i < stages_.size(); ++i) {
        if (started[i]) continue;
        const PlannedStage& s = stages_[i];
        bool ready = true;
        for (size_t d : s.needs) ready = ready && end[d] >= 0 && end[d] <= now;
        if (!ready) continue;
        const int width = trains(s.kind)      ? std::min(n, s.cores)
                          : s.kind == "demos" ? static_cast<int>((s.items + 7) / 8)
                                              : static_cast<int>(std::max<long>(1, s.items));
        const int take = std::min(std::max(1, width), free);
        if (s.cached || cpu[i] == 0) {
          end[i] = now;
        } else {
          if (free == 0 || (trains(s.kind) && take < std::min(n, s.cores))) continue;
          end[i] = now + cpu[i] / take;
          running.push_back({end[i], take});
          free -= take;
        }
        started[i] = true;
        ++done;
        progressed = true;
      }
      if (progressed) continue;
      if (running.empty()) break;  // cannot happen: every input is an earlier stage
      auto first = std::min_element(running.begin(), running.end());
      now = first->first;
      free += first->second;
      running.erase(first);
    }
    double last = now;
    for (double e : end) last = std::max(last, e);
    return last;
  }

  // <out>/calibration/rates.csv: "call,kind,items,seconds,cores" per calibrated stage.
  std::map<int, std::map<std::string, Rate>> calibration() const {
    std::map<int, std::map<std::string, Rate>> out;
    std::ifstream in(fs::path(out_dir_) / "calibration" / "rates.csv");
    std::string line;
    std::getline(in, line);
    while (std::getline(in, line)) {
      const std::vector<std::string> f = cells(line);
      if (f.size() != 5) continue;
      Rate& r = out[std::atoi(f[0].c_str())][f[1]];
      r.items += std::atol(f[2].c_str());
      r.cpu_seconds += std::atof(f[3].c_str()) * std::max(1, std::atoi(f[4].c_str()));
    }
    return out;
  }

  // Runs the call for real, shrunk, and keeps the rates of the stages it made.
  Value calibrate(Interpreter& in, int call, CallArgs& args, const lang::NativeFn& fn) {
    const std::string name = args.function();
    if (name == "demos") set_keyword(args, "per_tuple", Value::integer(1));
    if (name == "train_policy" || name == "finetune") {
      set_keyword(args, "steps",
                  Value::integer(std::min<int64_t>(100, keyword_int(args, "steps", 100))));
      if (keyword_string(args, "obs", "state") == "rgb") {
        set_keyword(args, "encoder_steps", Value::integer(100));  // and its rendered layouts
        set_keyword(args, "encoder_layouts", Value::integer(100));
        if (keyword_int(args, "encoder_grasps", 0) > 0)
          set_keyword(args, "encoder_grasps", Value::integer(25));
      }
    }
    if (name == "evaluate") {
      set_keyword(args, "trials", Value::integer(1));
      if (args.size() > 2) {
        design::Design d = design_arg(args, 2, "D");
        d.rows.resize(std::min<size_t>(2, d.rows.size()));
        args.positional()[2] = lang::make_native<DesignValue>(std::move(d));
      }
    }
    const fs::path csv = fs::path(out_dir_) / "stages.csv";
    const size_t before = rates_lines(csv).size();
    Value v = fn(in, args);
    std::vector<std::string> lines = rates_lines(csv);
    std::ofstream rates(fs::path(out_dir_) / "rates.csv", std::ios::app);
    if (fs::file_size(fs::path(out_dir_) / "rates.csv") == 0)
      rates << "call,kind,items,seconds,cores\n";
    for (size_t i = before; i < lines.size(); ++i) {
      const std::vector<std::string> f = cells(lines[i]);
      if (f.size() >= 7 && f[2] == "made")
        rates << call << "," << f[0] << "," << f[3] << "," << f[5] << "," << f[6] << "\n";
    }
    return v;
  }

  static std::vector<std::string> rates_lines(const fs::path& csv) {
    std::vector<std::string> lines;
    std::ifstream in(csv);
    for (std::string line; std::getline(in, line);) lines.push_back(line);
    return lines;
  }

  Interpreter& in_;
  bool calibrating_ = false, printed_ = false;
  std::string out_dir_;
  std::vector<int> cores_;
  int calls_ = 0;
  std::vector<PlannedStage> stages_;
  // Planned pretraining stages by the encoder's cache file, or on a planned dataset its
  // description.
  std::map<std::string, size_t> encoders_;
  std::map<std::string, int> calibrated_;  // calls calibrated, by builtin
};

std::shared_ptr<StagePlan> make_stage_plan(Interpreter& in) {
  return std::make_shared<StagePlan>(in);
}

Value plan_call(StagePlan& plan, Interpreter& in, CallArgs& args, const lang::NativeFn& fn) {
  return plan.call(in, args, fn);
}

void print_plan(StagePlan& plan) { plan.print(); }

bool is_planned(const lang::Value& v) { return planned(v) != nullptr; }

}  // namespace tess::runtime
