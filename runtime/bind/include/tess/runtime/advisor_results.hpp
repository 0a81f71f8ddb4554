// The advisor's side that reads results: fitting a coverage model to them, reading committed
// reports back as results, the model's file, and the report section of predictions.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "tess/runtime/advisor_value.hpp"
#include "tess/runtime/result_value.hpp"

namespace tess::report {
class Page;
}

namespace tess::runtime {

// The model as JSON ("tessera-coverage-model-1") and back; a damaged file is an error naming it.
std::string model_to_json(const design::CoverageModel& m);
design::CoverageModel model_from_json(const std::string& text, const std::string& path);

// The results a report's per_tuple.csv holds, one per training set, in the file's order.
std::vector<ResultData> results_from_csv(const std::string& path);

// report()'s `predictions:` (one prediction or nil per result), and the section it draws:
// predicted against measured OOD success per set, and success per tuple.
std::vector<const PredictionValue*> predictions_arg(const lang::CallArgs& a, size_t n);
void prediction_section(report::Page& page, const std::vector<const ResultData*>& rs,
                        const std::vector<const PredictionValue*>& ps,
                        const std::filesystem::path& dir);

// fit and read_results.
void define_fit_builtins(lang::Interpreter& in);
// save and load for models, wrapping the save and load defined before (which must be).
void define_model_save_load(lang::Interpreter& in);

}  // namespace tess::runtime
