// Evaluation results as script values: what `evaluate` returns, `report` draws and `save` keeps.
#pragma once
#include <map>
#include <string>
#include <vector>

#include "tess/lang/interpreter.hpp"

namespace tess::runtime {

struct TupleSummary {
  std::vector<std::string> tuple;  // level names
  bool in_train = false;
  int seen = 0;                    // seen-pair count (strength 2) against the training design
  int episodes = 0, successes = 0; // over every policy evaluated
  double success() const { return episodes ? 100.0 * successes / episodes : 0.0; }
};

struct RunSummary {  // one policy (one training seed)
  double total = 0, id = 0, ood = 0;
  double same_receptacle = 0, same_receptacle_id = 0, same_receptacle_ood = 0;
};

// Plain data, so a result is stored as JSON and read back identical.
struct ResultData {
  std::string task, label;
  std::vector<std::string> factors;
  std::vector<std::string> stage_names;  // "stage 1: pick(o1)" ... from the task's first tuple
  int budget = 0;                        // tuples in the training design
  int trials = 0;
  std::vector<RunSummary> runs;
  double total = 0, id = 0, ood = 0;  // means over runs (percent; NaN: no such tuples)
  // Same-receptacle violations given a first placement (two-stage tasks), over all / ID / OOD tuples.
  double same_receptacle = 0, same_receptacle_id = 0, same_receptacle_ood = 0;
  double total_sem = 0, id_sem = 0, ood_sem = 0;           // standard errors over runs (0 for one run)
  std::vector<TupleSummary> tuples;
  std::vector<int> stage_reached;                          // episodes that reached stage i
  std::map<std::string, int> failures;                     // class -> episodes
  std::map<std::string, int> flow;                         // "k:class": episodes that reached k stages and ended so
  int episodes = 0;
  double seen_correlation = 0;  // Pearson r of seen pairs and success over OOD tuples (NaN if undefined)
  std::vector<std::string> videos;
};

std::string to_json(const ResultData& r);
ResultData result_from_json(const std::string& text, const std::string& path);

class ResultValue : public lang::NativeObject {
 public:
  explicit ResultValue(ResultData d) : data(std::move(d)) {}
  std::string type_name() const override { return "result"; }
  std::string repr() const override;
  bool get_field(const std::string& name, lang::Value& out) const override;
  std::vector<std::string> field_names() const override;

  ResultData data;
};

void define_result_builtins(lang::Interpreter& in);
// save(x, path) and load(path) for datasets, policies and results.
void define_save_load_builtins(lang::Interpreter& in);
// report(results, path): the HTML page of plots and tables.
void define_report_builtins(lang::Interpreter& in);

}  // namespace tess::runtime
