// The on-disk cache every experiment stage writes into: a key made of everything that
// determines a result, and derived seeds, so a rerun finds finished work under the same name.
#pragma once
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <initializer_list>
#include <string>

#include "tess/base/fnv1a.hpp"
#include "tess/lang/interpreter.hpp"

namespace tess::runtime {

// Bumped whenever a change to the code changes what a cached stage would contain.
inline constexpr const char* kCacheVersion = "tessera-cache-2";

// 16 hex digits of the content hash (base::Fnv1a) of kCacheVersion and `description`.
std::string cache_key(const std::string& description);

// <out>/cache, created on first use.
std::filesystem::path cache_dir(const lang::Interpreter& in);

// A well-mixed seed from a base seed and indices (SplitMix64 steps), so that episode (i, k)
// gets the same seed whatever else the run does.
std::uint64_t derive_seed(std::uint64_t base, std::initializer_list<std::uint64_t> indices);

// Worker processes for this run: --jobs, or one per core.
int jobs_of(const lang::Interpreter& in);

// Where a run's time went: started when a stage (demos, train, finetune, evaluate) begins, and
// finished with cached() or made(); each appends a line "stage,file,status,items,unit,seconds"
// to <out>/stages.csv.
class StageTimer {
 public:
  StageTimer(const lang::Interpreter& in, std::string stage, std::filesystem::path file);
  void cached() const { write("cached", 0, ""); }
  void made(long items, const std::string& unit) const { write("made", items, unit); }

 private:
  void write(const char* status, long items, const std::string& unit) const;
  std::filesystem::path log_, file_;
  std::string stage_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace tess::runtime
