// A fresh directory per test, removed afterwards, so tests can run in parallel.
#pragma once
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "synthetic.hpp"

namespace tess::data::testing {

class DataTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = std::filesystem::temp_directory_path() /
           ("tess_data_" + std::string(info->test_suite_name()) + "_" + info->name() + "_" +
            std::to_string(::getpid()));
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string file(const std::string& name) const { return (dir_ / name).string(); }
  // Every entry of the directory, to check that nothing is left behind.
  std::vector<std::string> listing() const {
    std::vector<std::string> names;
    for (const auto& e : std::filesystem::directory_iterator(dir_))
      names.push_back(e.path().filename().string());
    return names;
  }
  // Writes `n` synthetic demos (tuples cycling) to `path`.
  void write(const std::string& path, int n, SyntheticShape shape = {}, int first_seed = 0,
             WriteOptions options = {}) const {
    DatasetWriter w(path, synthetic_info(), options);
    for (int i = 0; i < n; ++i)
      w.add(synthetic_demo(first_seed + i, synthetic_tuple(first_seed + i), shape));
    w.finish();
  }
  std::filesystem::path dir_;
};

// Runs `fn`, which must throw DataError, and returns its message.
template <class Fn>
std::string error_of(Fn&& fn) {
  try {
    fn();
  } catch (const DataError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no DataError thrown";
  return "";
}

}  // namespace tess::data::testing
