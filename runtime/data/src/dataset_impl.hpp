// What an opened Dataset keeps: the open file, file-level info and every demo's metadata, all
// validated by open_dataset().
#pragma once
#include <string>
#include <vector>

#include "hdf5_util.hpp"
#include "layout.hpp"

namespace tess::data {

struct DemoMeta {
  std::string name;  // "demo_3"
  std::string task;
  std::vector<std::string> factors, tuple;
  std::uint64_t seed = 0;
  int attempts = 1;
  long steps = 0;
};

struct Dataset::Impl {
  std::string path;
  DatasetInfo info;
  Handle file;
  std::vector<DemoMeta> demos;  // in demo number order
  Dims dims;
  long total = 0;
  std::vector<int> train, valid;
  // The demo indices a mask lists, checked against the demos (names must exist, once each).
  std::vector<int> read_mask(const std::string& name) const;
  // Opens `path` and validates everything but the array contents.
  void open(const std::string& path);
};

// The demo groups under `data`, sorted by number (robomimic's order); anything else is an error.
std::vector<std::string> demo_names(hid_t data, const Where& w);

}  // namespace tess::data
