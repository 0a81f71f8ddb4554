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
  // A dataset a cluster job is still making (--executor slurm): its file and attributes, which
  // a stage call reading it needs to be queued behind that job. Only stage calls see one.
  DatasetValue(std::string path, data::DatasetInfo info)
      : promised_path_(std::move(path)), promised_info_(std::move(info)) {}
  std::string type_name() const override { return "dataset"; }
  std::string repr() const override;
  bool get_field(const std::string& name, lang::Value& out) const override;
  std::vector<std::string> field_names() const override;
  bool length(int64_t& out) const override;
  bool index(lang::Interpreter& in, const lang::Value& key, lang::Value& out) const override;

  const std::string& path() const { return data ? data->path() : promised_path_; }
  const data::DatasetInfo& info() const { return data ? data->info() : promised_info_; }

  std::shared_ptr<const data::Dataset> data;  // null while a job makes it

 private:
  std::string promised_path_;
  data::DatasetInfo promised_info_;
};

const DatasetValue& dataset_arg(const lang::CallArgs& a, size_t i, std::string_view name);

// Opens a dataset file for load(); errors name the file and the key.
lang::Value open_dataset(const std::string& path);

void define_dataset_builtins(lang::Interpreter& in, const std::shared_ptr<StageCalls>& calls);

}  // namespace tess::runtime
