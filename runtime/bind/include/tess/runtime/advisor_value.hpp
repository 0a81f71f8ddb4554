// The design advisor as script values: coverage models (fit), predictions (predict), and the
// builtins predict, recommend, stair and l_shape.
#pragma once

#include <string>

#include "tess/design/coverage_model.hpp"
#include "tess/lang/interpreter.hpp"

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

// predict, recommend, stair and l_shape: they need only the design library, so they run without
// opening the runtime's heavy module (fit and read_results are in advisor_results.hpp).
void define_advisor_builtins(lang::Interpreter& in);

}  // namespace tess::runtime
