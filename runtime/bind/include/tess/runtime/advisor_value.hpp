// The design advisor as script values: coverage models (fit), predictions (predict), and the
// builtins recommend, stair and l_shape; save and load learn the model's file.
#pragma once

#include <filesystem>
#include <string>

#include "tess/design/coverage_model.hpp"
#include "tess/lang/interpreter.hpp"
#include "tess/runtime/result_value.hpp"

namespace tess::report {
class Page;
}

namespace tess::runtime {

class ModelValue : public lang::NativeObject {
 public:
  explicit ModelValue(design::CoverageModel m) : model(std::move(m)) {}
  std::string type_name() const override { return "coverage_model"; }
  std::string repr() const override;
  bool get_field(const std::string& name, lang::Value& out) const override;
  std::vector<std::string> field_names() const override;

  design::CoverageModel model;
};

class PredictionValue : public lang::NativeObject {
 public:
  explicit PredictionValue(design::Prediction p, std::shared_ptr<const design::Space> s)
      : prediction(std::move(p)), space(std::move(s)) {}
  std::string type_name() const override { return "prediction"; }
  std::string repr() const override;
  bool get_field(const std::string& name, lang::Value& out) const override;
  std::vector<std::string> field_names() const override;

  design::Prediction prediction;
  std::shared_ptr<const design::Space> space;
};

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

// fit, predict, recommend, stair, l_shape, read_results.
void define_advisor_builtins(lang::Interpreter& in);
// save and load for models, wrapping the save and load defined before (which must be).
void define_model_save_load(lang::Interpreter& in);

}  // namespace tess::runtime
