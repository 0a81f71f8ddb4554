// The Slurm executor: stages run as cluster jobs instead of in this process.
//
// Each stage's spec is written to <cache>/slurm/<kind>-<key>.json; the stages of one call go to
// `sbatch` as one job array (split to stay under the cluster's MaxArraySize), whose tasks each
// run `tessera stage SPEC` (the worker command) and log to <cache>/slurm/logs/<kind>-JOB_TASK.log.
// The cache folder must be on a file system every node sees, at the same path. The driver polls
// `squeue` until the tasks leave the queue, then checks each stage's output; a task that ended
// without it, or with a damaged one, is an error naming the stage, its job, how it ended and its
// log. Finished stages are
// cache entries, so running the script again reuses them and submits only the rest.
#pragma once
#include <chrono>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace tess::experiment {

struct Stage;
struct StageContext;

struct SlurmSettings {
  std::vector<std::string> sbatch_args;  // from --slurm "...", e.g. --partition=cpu --time=2:00:00
  std::filesystem::path worker;          // the tessera executable the jobs run
  std::chrono::milliseconds poll{1000};  // how often squeue is asked
  std::chrono::seconds unreachable{60};  // how long the controller may not answer before giving up
};

// Settings from --slurm's text (split on blanks), with this executable as the worker (or the
// command TESSERA_WORKER names, given the same arguments). Throws
// std::runtime_error when sbatch or squeue is not on PATH.
SlurmSettings slurm_settings(const std::string& sbatch_options);

// Runs `stages` (independent of each other) as one job array and returns when every one has
// written its output; on_done(done) is told as they finish. Throws std::runtime_error naming
// the stage when sbatch fails, the controller stops answering, or a task ends without its output
// (cancelled, killed, failed, or its output truncated: that file is moved aside to "*.bad").
void run_on_slurm(const SlurmSettings& settings, const std::vector<const Stage*>& stages,
                  const StageContext& context, const std::function<void(int done)>& on_done = {});

}  // namespace tess::experiment
