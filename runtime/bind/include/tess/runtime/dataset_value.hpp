// Datasets as script values, and the builtins that make, open and show them.
#pragma once
#include <memory>
#include <string>

#include "tess/data/dataset.hpp"
#include "tess/lang/interpreter.hpp"
#include "tess/runtime/stage_jobs.hpp"

namespace tess::runtime {

// An opened dataset. len(d) is its demos, d[i] a record of demo i (tuple, seed, steps,
// attempts); prints as the dataset's summary.
class DatasetValue : public lang::NativeObject {
 public:
  explicit DatasetValue(std::shared_ptr<const data::Dataset> d) : data(std::move(d)) {}
  std::string type_name() const override { return "dataset"; }
  std::string repr() const override;
  bool get_field(const std::string& name, lang::Value& out) const override;
  std::vector<std::string> field_names() const override;
  bool length(int64_t& out) const override;
  bool index(lang::Interpreter& in, const lang::Value& key, lang::Value& out) const override;

  std::shared_ptr<const data::Dataset> data;
};

const DatasetValue& dataset_arg(const lang::CallArgs& a, size_t i, std::string_view name);

// Opens a dataset file for load(); errors name the file and the key.
lang::Value open_dataset(const std::string& path);

void define_dataset_builtins(lang::Interpreter& in, const std::shared_ptr<StageCalls>& calls);

}  // namespace tess::runtime
