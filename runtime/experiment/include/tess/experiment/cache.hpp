// The on-disk cache every experiment stage writes into: a key made of everything that
// determines a result, derived seeds, and where a stage's time went.
#pragma once
#include <atomic>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <initializer_list>
#include <memory>
#include <string>
#include <vector>

namespace tess::experiment {

// Bumped whenever a change to the code changes what a cached stage would contain.
inline constexpr const char* kCacheVersion = "tessera-cache-2";

// 16 hex digits of the content hash (base::Fnv1a) of kCacheVersion and `description`.
std::string cache_key(const std::string& description);

// A well-mixed seed from a base seed and indices (SplitMix64 steps), so that episode (i, k)
// gets the same seed whatever else the run does.
std::uint64_t derive_seed(std::uint64_t base, std::initializer_list<std::uint64_t> indices);

struct SlurmSettings;
struct Stage;

// Where stages run: the cache folder they read and write, the run's output folder (for its
// stages.csv and videos), the worker processes they may use, the flag Ctrl-C sets, and the
// cluster they are submitted to (null: this machine).
struct StageContext {
  std::filesystem::path out_dir;
  int jobs = 1;
  const std::atomic<bool>* interrupt = nullptr;
  std::shared_ptr<const SlurmSettings> slurm;
  bool log_stages = true;  // whether stages append their lines to <out>/stages.csv
  bool dry_run = false;    // `tessera plan`: a stage not made throws StageNotMade instead
  // --executor slurm: the jobs whose success the jobs submitted here wait for in the queue
  // (sbatch --dependency=afterok), and who is told, once they are submitted, the stage that
  // makes the call's value with its job (so that the calls reading it can be queued behind it).
  std::vector<std::string> slurm_after;
  std::function<void(const Stage& stage, const std::string& job)> slurm_submitted;
  std::filesystem::path cache_dir() const;  // <out_dir>/cache, created on first use
};

// What a dry run throws instead of making a stage: its kind, its size in its unit, and the cores
// it takes.
struct StageNotMade {
  std::string kind;
  long items = 0;
  std::string unit;
  int cores = 1;
  std::string output;  // the entry it would make, where stages of several calls share one
};

// Where a run's time went: started when a stage (demos, train, finetune, evaluate) begins, and
// finished with cached() or made(); each appends a line
// "stage,file,status,items,unit,seconds,cores" to <out>/stages.csv (cores: the stage's threads
// or worker processes; 0 means the context's jobs).
class StageTimer {
 public:
  StageTimer(const StageContext& context, std::string stage, std::filesystem::path file,
             int cores = 0);
  void cached() const { write("cached", 0, ""); }
  void made(long items, const std::string& unit) const { write("made", items, unit); }

 private:
  void write(const char* status, long items, const std::string& unit) const;
  std::filesystem::path log_, file_;
  std::string stage_;
  int cores_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace tess::experiment
