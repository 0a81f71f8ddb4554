// The Slurm executor: job arrays through sbatch, watched with squeue (see slurm.hpp).
#include "tess/experiment/slurm.hpp"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "tess/base/atomic_file.hpp"
#include "tess/experiment/cache.hpp"
#include "tess/experiment/stage.hpp"

extern char** environ;

namespace tess::experiment {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

struct CommandResult {
  int status = -1;     // exit code; -1 when it could not start or died by a signal
  std::string output;  // stdout and stderr together
};

// Runs argv[0] (looked up on PATH) and returns its exit code and output.
CommandResult run_command(const std::vector<std::string>& argv) {
  int pipe_fds[2];
  if (pipe(pipe_fds) != 0) throw std::runtime_error("pipe failed");
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, pipe_fds[1], 1);
  posix_spawn_file_actions_adddup2(&actions, pipe_fds[1], 2);
  posix_spawn_file_actions_addclose(&actions, pipe_fds[0]);
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  const int spawned = posix_spawnp(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  close(pipe_fds[1]);
  CommandResult r;
  if (spawned != 0) {
    close(pipe_fds[0]);
    r.output = argv[0] + ": cannot run it (" + std::strerror(spawned) + ")";
    return r;
  }
  char buf[4096];
  for (ssize_t n; (n = read(pipe_fds[0], buf, sizeof buf)) > 0;) r.output.append(buf, n);
  close(pipe_fds[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  if (WIFEXITED(status)) r.status = WEXITSTATUS(status);
  while (!r.output.empty() && (r.output.back() == '\n' || r.output.back() == ' '))
    r.output.pop_back();
  return r;
}

bool on_path(const std::string& program) {
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "");
  for (std::string dir; std::getline(dirs, dir, ':');)
    if (!dir.empty() && access((fs::path(dir) / program).c_str(), X_OK) == 0) return true;
  return false;
}

// The cluster's MaxArraySize (array indices stay below it); Slurm's default when not shown.
int max_array_size() {
  const CommandResult r = run_command({"scontrol", "show", "config"});
  std::stringstream lines(r.output);
  for (std::string line; std::getline(lines, line);)
    if (line.rfind("MaxArraySize", 0) == 0) {
      const auto eq = line.find('=');
      if (eq != std::string::npos) return std::max(1, std::atoi(line.c_str() + eq + 1));
    }
  return 1001;
}

// "JOB_TASK" -> its JobState and ExitCode, as `scontrol show job` keeps them after it ends.
std::string how_it_ended(const std::string& task) {
  const CommandResult r = run_command({"scontrol", "-o", "show", "job", task});
  std::string state, code;
  std::stringstream words(r.output);
  for (std::string w; words >> w;) {
    if (w.rfind("JobState=", 0) == 0) state = w.substr(9);
    if (w.rfind("ExitCode=", 0) == 0) code = w.substr(9);
  }
  if (state.empty()) return "it is no longer known to the controller";
  return state + (code.empty() ? "" : ", exit code " + code);
}

std::string describe_stage(const Stage& s) { return std::string(s.kind()) + " stage " + s.key; }

// One submitted array: its job id, and the stages of its tasks 0, 1, ...
struct Array {
  std::string job;
  std::vector<const Stage*> stages;
  fs::path logs;
  std::string kind;
  std::vector<std::string> after;  // the jobs it waited on
  fs::path log(size_t task) const {
    return logs / (kind + "-" + job + "_" + std::to_string(task) + ".log");
  }
};

Array submit(const SlurmSettings& settings, const std::vector<const Stage*>& stages,
             const std::vector<std::string>& after, const StageContext& context) {
  const fs::path dir = fs::absolute(context.cache_dir() / "slurm");
  Array a;
  a.stages = stages;
  a.after = after;
  a.kind = stages.front()->kind();
  a.logs = dir / "logs";
  fs::create_directories(a.logs);
  std::string list;
  for (const Stage* s : stages) {
    const fs::path spec = dir / (std::string(s->kind()) + "-" + s->key + ".json");
    write_spec(*s, spec);
    list += spec.string() + "\n";
  }
  const std::string name = a.kind + "-" + cache_key(list);
  base::write_file_atomic((dir / (name + ".list")).string(), list);
  // The task's spec is line TASK+1 of the list; its cores are the job's --cpus-per-task.
  const fs::path script = dir / (name + ".sh");
  base::write_file_atomic(script.string(),
                          "#!/bin/sh\n"
                          "spec=$(sed -n \"$((SLURM_ARRAY_TASK_ID + 1))p\" '" +
                              (dir / (name + ".list")).string() +
                              "')\n"
                              "exec '" +
                              settings.worker.string() + "' stage \"$spec\" --out '" +
                              fs::absolute(context.out_dir).string() +
                              "' --jobs \"${SLURM_CPUS_PER_TASK:-1}\"\n");
  std::vector<std::string> argv = {"sbatch",
                                   "--parsable",
                                   "--array=0-" + std::to_string(stages.size() - 1),
                                   "--job-name=tessera-" + a.kind,
                                   "--chdir=" + fs::current_path().string(),
                                   "--output=" + (a.logs / (a.kind + "-%A_%a.log")).string()};
  if (!after.empty()) {
    std::string ids;
    for (const std::string& job : after) ids += ":" + job;
    argv.push_back("--dependency=afterok" + ids);
    argv.push_back("--kill-on-invalid-dep=yes");  // a failed input cancels it, not strands it
  }
  argv.insert(argv.end(), settings.sbatch_args.begin(), settings.sbatch_args.end());
  argv.push_back(script.string());
  const CommandResult r = run_command(argv);
  if (r.status != 0)
    throw std::runtime_error("slurm: sbatch did not take the " + std::to_string(stages.size()) +
                             " " + a.kind + " stage(s), first " + describe_stage(*stages.front()) +
                             ": " + r.output);
  a.job = r.output.substr(0, r.output.find(';'));  // "JOB" or "JOB;CLUSTER"
  return a;
}

// The tasks of `job` still in the queue (pending, running or completing), or nothing when
// squeue fails (then `error` says why).
std::optional<std::set<size_t>> queued_tasks(const std::string& job, std::string& error) {
  const CommandResult r = run_command({"squeue", "-h", "-r", "-j", job, "-o", "%i"});
  if (r.status != 0) {
    // A job that has left the controller's memory is "Invalid job id": it is not queued.
    if (r.output.find("Invalid job id") != std::string::npos) return std::set<size_t>{};
    error = r.output;
    return std::nullopt;
  }
  std::set<size_t> tasks;
  std::stringstream lines(r.output);
  try {
    for (std::string id; lines >> id;) {
      const auto us = id.find('_');
      if (us == std::string::npos) continue;
      const std::string task = id.substr(us + 1);
      if (!task.empty() && task[0] == '[') {  // a pending range "[0-7]" or "[2,4-5%2]"
        std::stringstream parts(task.substr(1, task.find_first_of("]%") - 1));
        for (std::string p; std::getline(parts, p, ',');) {
          const auto dash = p.find('-');
          const size_t lo = std::stoul(p),
                       hi = dash == std::string::npos ? lo : std::stoul(p.substr(dash + 1));
          for (size_t t = lo; t <= hi; ++t) tasks.insert(t);
        }
      } else {
        tasks.insert(std::stoul(task));
      }
    }
  } catch (const std::logic_error&) {
    // Not a list of job ids: a squeue that timed out on a silent controller can still exit 0
    // with its complaint ("slurm_load_jobs error: ...") in the output.
    error = r.output;
    return std::nullopt;
  }
  return tasks;
}

void cancel(const std::vector<Array>& arrays) {
  std::vector<std::string> argv = {"scancel"};
  for (const Array& a : arrays) argv.push_back(a.job);
  run_command(argv);
}

// Why the stage's output is not usable, moving a damaged file aside; empty when it is.
std::string output_problem(const Stage& stage) {
  if (!made(stage)) return "it wrote no " + stage.output.string();
  try {
    verify_output(stage);
    return "";
  } catch (const std::exception& e) {
    const fs::path bad = stage.output.string() + ".bad";
    std::error_code ec;
    fs::rename(stage.output, bad, ec);
    return "its output is damaged: " + std::string(e.what()) + " (moved aside to " + bad.string() +
           ")";
  }
}

}  // namespace

SlurmSettings slurm_settings(const std::string& sbatch_options) {
  for (const char* program : {"sbatch", "squeue", "scontrol"})
    if (!on_path(program))
      throw std::runtime_error(std::string("--executor slurm: ") + program +
                               " is not on PATH (install Slurm's client commands, Debian's "
                               "slurm-client, or run with --executor local)");
  SlurmSettings s;
  std::stringstream words(sbatch_options);
  for (std::string w; words >> w;) s.sbatch_args.push_back(w);
  // TESSERA_WORKER: a command the jobs run instead of this executable, with its arguments (for
  // example a wrapper that loads the cluster's modules first).
  const char* worker = std::getenv("TESSERA_WORKER");
  s.worker = worker && *worker ? fs::path(worker) : fs::read_symlink("/proc/self/exe");
  if (const char* patience = std::getenv("TESSERA_SLURM_PATIENCE"); patience && *patience) {
    char* end = nullptr;
    const long seconds = std::strtol(patience, &end, 10);
    if (*end != '\0' || seconds < 1)
      throw std::runtime_error(std::string("TESSERA_SLURM_PATIENCE must be a number of seconds, 1 "
                                           "or more, not '") +
                               patience + "'");
    s.unreachable = std::chrono::seconds(seconds);
  }
  return s;
}

bool run_on_slurm_unless_made(const Stage& stage, const StageContext& context) {
  if (made(stage)) return true;
  run_on_slurm(*context.slurm, {{&stage}}, context);
  return false;
}

void run_on_slurm(const SlurmSettings& settings,
                  const std::vector<std::vector<const Stage*>>& levels, const StageContext& context,
                  const std::function<void(int done)>& on_done) {
  const size_t chunk = static_cast<size_t>(max_array_size());
  std::vector<Array> arrays;
  std::vector<std::string> after = context.slurm_after;
  size_t stages = 0;
  for (const std::vector<const Stage*>& level : levels) {
    if (level.empty()) continue;
    std::vector<std::string> jobs;
    for (size_t i = 0; i < level.size(); i += chunk) {
      arrays.push_back(
          submit(settings, {level.begin() + i, level.begin() + std::min(level.size(), i + chunk)},
                 after, context));
      jobs.push_back(arrays.back().job);
    }
    stages += level.size();
    after = jobs;
  }
  if (arrays.empty()) return;
  if (context.slurm_submitted)
    context.slurm_submitted(*arrays.back().stages.front(), arrays.back().job);
  std::map<std::pair<size_t, size_t>, Clock::time_point> left;  // (array, task) -> when it left
  std::set<std::pair<size_t, size_t>> finished;
  Clock::time_point answered = Clock::now();
  while (finished.size() < stages) {
    if (context.interrupt && context.interrupt->load()) {
      cancel(arrays);
      throw std::runtime_error("slurm: interrupted; the run's jobs were cancelled");
    }
    for (size_t ai = 0; ai < arrays.size(); ++ai) {
      const Array& a = arrays[ai];
      std::string error;
      const auto queued = queued_tasks(a.job, error);
      if (!queued) {
        if (Clock::now() - answered > settings.unreachable)
          throw std::runtime_error("slurm: the controller has not answered for " +
                                   std::to_string(settings.unreachable.count()) + " s while job " +
                                   a.job + " (" + describe_stage(*a.stages.front()) +
                                   ", ...) was queued: " + error +
                                   "; the jobs may still run: run the script again to resume");
        continue;
      }
      answered = Clock::now();
      for (size_t t = 0; t < a.stages.size(); ++t) {
        const auto id = std::make_pair(ai, t);
        if (finished.count(id) || queued->count(t)) continue;
        const Stage& s = *a.stages[t];
        const auto since = left.emplace(id, Clock::now()).first->second;
        // A file another node wrote may take a moment to show here (NFS attribute caches).
        if (!made(s) && Clock::now() - since < std::chrono::seconds(10)) continue;
        const std::string problem = output_problem(s);
        std::string waited;
        for (const std::string& job : a.after) waited += (waited.empty() ? "" : ", ") + job;
        if (!problem.empty())
          throw std::runtime_error("slurm: " + describe_stage(s) + " (job " + a.job + "_" +
                                   std::to_string(t) + ", " +
                                   how_it_ended(a.job + "_" + std::to_string(t)) +
                                   (waited.empty() ? "" : ", queued behind job " + waited) +
                                   "): " + problem + "; log: " + a.log(t).string() +
                                   "; finished stages are kept: run the script again to resume");
        finished.insert(id);
        if (on_done) on_done(static_cast<int>(finished.size()));
      }
    }
    if (finished.size() < stages) std::this_thread::sleep_for(settings.poll);
  }
}

}  // namespace tess::experiment
