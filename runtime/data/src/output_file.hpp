// A dataset file under construction at "<path>.tmp-<pid>": the writer and merge fill its `data`
// group; commit() adds the file-level attributes and masks, validates the whole file by opening
// it, and renames it onto the final path. Destroyed uncommitted, it removes the temporary.
#pragma once
#include <string>

#include "hdf5_util.hpp"
#include "tess/base/atomic_file.hpp"
#include "tess/data/dataset.hpp"

namespace tess::data {

class OutputFile {
 public:
  OutputFile(std::string path, DatasetInfo info, WriteOptions options);
  ~OutputFile();
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  hid_t data() const { return data_; }
  const std::string& path() const { return path_; }
  const std::string& temp_path() const { return temp_.temp(); }
  const WriteOptions& options() const { return options_; }

  // `demos` groups demo_0.. are in `data`, holding `total` samples and `demo_attempts` planner
  // episodes; DatasetInfo::attempts == 0 means "exactly those".
  void commit(int demos, long total, long demo_attempts);

 private:
  std::string path_;
  base::TempFile temp_;  // destroyed after the body of ~OutputFile closed the HDF5 file
  DatasetInfo info_;
  WriteOptions options_;
  Handle file_, data_;
  bool committed_ = false;
};

}  // namespace tess::data
