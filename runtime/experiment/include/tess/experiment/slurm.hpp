// The Slurm executor: stages run as cluster jobs instead of in this process.
//
// Each stage's spec is written to <cache>/slurm/<kind>-<key>.json; the stages of one call go to
// `sbatch` as job arrays, split to stay under the cluster's MaxArraySize (a call's demo shards
// as one array, and their merge as a job queued behind it), whose tasks each run
// `tessera stage SPEC` (the worker command) and log to <cache>/slurm/logs/<kind>-JOB_TASK.log.
// A call that reads another call's value is queued behind that call's job (afterok) as soon as
// it is submitted. The cache folder must be on a file system every node sees, at the same path.
// The driver polls `squeue` until the tasks leave the queue, then checks each stage's output; a
// task that ended without it, or with a damaged one, is an error naming the stage, its job, how
// it ended and its log. Finished stages are cache entries, so running the script again reuses
// them and submits only the rest.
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
// command TESSERA_WORKER names, given the same arguments), waiting TESSERA_SLURM_PATIENCE seconds
// (default 60) for a controller that does not answer. Throws
// std::runtime_error when sbatch or squeue is not on PATH.
SlurmSettings slurm_settings(const std::string& sbatch_options);

// Runs `levels` of stages as job arrays and returns when every stage has written its output;
// on_done(done) is told as they finish. The stages of a level are independent of each other;
// each level's jobs wait in the queue until the previous level's jobs (the first level's:
// context.slurm_after) have succeeded (sbatch --dependency=afterok), and are cancelled when one
// of those fails. Once everything is submitted, context.slurm_submitted is told the last
// level's first stage and its job. Throws std::runtime_error naming the stage when sbatch fails,
// the controller stops answering, or a task ends without its output (cancelled, killed, failed,
// or its output truncated: that file is moved aside to "*.bad").
void run_on_slurm(const SlurmSettings& settings,
                  const std::vector<std::vector<const Stage*>>& levels, const StageContext& context,
                  const std::function<void(int done)>& on_done = {});

// A call's one stage under --executor slurm: runs it as a cluster job as above unless its output
// is made already, and returns whether it was (the caller then reads the output back).
bool run_on_slurm_unless_made(const Stage& stage, const StageContext& context);

}  // namespace tess::experiment
