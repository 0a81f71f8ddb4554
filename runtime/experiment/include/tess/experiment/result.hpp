// The result of an evaluation: what the evaluate stage writes (JSON), `report` draws and scripts
// read; and the statistics that summarise its runs the way the paper reports them.
#pragma once
#include <map>
#include <string>
#include <vector>

#include "tess/experiment/evaluate.hpp"

namespace tess::experiment {

struct TupleSummary {
  std::vector<std::string> tuple;  // level names
  bool in_train = false;
  int seen = 0;                     // seen-pair count (strength 2) against the training design
  int episodes = 0, successes = 0;  // over every policy evaluated
  double success() const { return episodes ? 100.0 * successes / episodes : 0.0; }
};

struct RunSummary {  // one policy (one training seed)
  double total = 0, id = 0, ood = 0;
  double same_receptacle = 0, same_receptacle_id = 0, same_receptacle_ood = 0;
  // This policy's episodes by failure class ("none": succeeded); empty when not recorded (a
  // result cached by an older tessera, or read from a CSV).
  std::map<std::string, int> failures;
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
  // Same-receptacle violations given a first placement (two-stage tasks), over all / ID / OOD
  // tuples.
  double same_receptacle = 0, same_receptacle_id = 0, same_receptacle_ood = 0;
  double total_sem = 0, id_sem = 0, ood_sem = 0;  // standard errors over runs (0 for one run)
  std::vector<TupleSummary> tuples;
  std::vector<int> stage_reached;       // episodes that reached stage i
  std::map<std::string, int> failures;  // class -> episodes
  std::map<std::string, int> flow;      // "k:class": episodes that reached k stages and ended so
  int episodes = 0;
  double seen_correlation =
      0;  // Pearson r of seen pairs and success over OOD tuples (NaN if undefined)
  std::vector<std::string> videos;
};

// The summary numbers of a result and of a run, each declared once with its name: the JSON
// file, the script's fields and the report all go through these tables. NaN is JSON null.
struct ResultNumber {
  const char* name;
  double ResultData::*member;
};
inline constexpr ResultNumber kResultNumbers[] = {
    {"total", &ResultData::total},
    {"id", &ResultData::id},
    {"ood", &ResultData::ood},
    {"total_sem", &ResultData::total_sem},
    {"id_sem", &ResultData::id_sem},
    {"ood_sem", &ResultData::ood_sem},
    {"same_receptacle", &ResultData::same_receptacle},
    {"same_receptacle_id", &ResultData::same_receptacle_id},
    {"same_receptacle_ood", &ResultData::same_receptacle_ood},
    {"seen_correlation", &ResultData::seen_correlation},
};
struct RunNumber {
  const char* name;
  double RunSummary::*member;
};
inline constexpr RunNumber kRunNumbers[] = {
    {"total", &RunSummary::total},
    {"id", &RunSummary::id},
    {"ood", &RunSummary::ood},
    {"same_receptacle", &RunSummary::same_receptacle},
    {"same_receptacle_id", &RunSummary::same_receptacle_id},
    {"same_receptacle_ood", &RunSummary::same_receptacle_ood},
};

std::string to_json(const ResultData& r);
// Throws std::runtime_error naming `path`.
ResultData result_from_json(const std::string& text, const std::string& path);

// Sums a run's episodes into the result and returns its summary line.
RunSummary add_run(ResultData& r, const EvalResult& e);
// The means and standard errors over runs and the seen-pair correlation, from runs and tuples.
void finish(ResultData& r);

}  // namespace tess::experiment
