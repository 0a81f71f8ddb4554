// Evaluation results as script values: what `evaluate` returns, `report` draws and `save` keeps.
#pragma once
#include <string>
#include <vector>

#include "tess/experiment/result.hpp"
#include "tess/lang/interpreter.hpp"
#include "tess/runtime/stage_jobs.hpp"

namespace tess::runtime {

// The result's data and its JSON form live with the evaluate stage.
using experiment::result_from_json;
using experiment::ResultData;
using experiment::RunSummary;
using experiment::to_json;
using experiment::TupleSummary;

class ResultValue : public lang::NativeObject {
 public:
  explicit ResultValue(ResultData d) : data(std::move(d)) {}
  std::string type_name() const override { return "result"; }
  std::string repr() const override;
  bool get_field(const std::string& name, lang::Value& out) const override;
  std::vector<std::string> field_names() const override;

  ResultData data;
};

void define_result_builtins(lang::Interpreter& in, const std::shared_ptr<StageCalls>& calls);
// save(x, path) and load(path) for datasets, policies and results.
void define_save_load_builtins(lang::Interpreter& in);
// report(results, path): the HTML page of plots and tables.
void define_report_builtins(lang::Interpreter& in);

}  // namespace tess::runtime
