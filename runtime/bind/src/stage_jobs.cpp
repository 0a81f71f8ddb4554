// Stage calls as handles run by forked workers (see stage_jobs.hpp).
#include "tess/runtime/stage_jobs.hpp"

#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <thread>
#include <vector>

#include "tess/experiment/stage.hpp"
#include "tess/experiment/workers.hpp"
#include "tess/runtime/stage_plan.hpp"

namespace tess::runtime {

using lang::CallArgs;
using lang::Interpreter;
using lang::Value;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

StageWorkerState& stage_worker_state() {
  static StageWorkerState state;
  return state;
}

namespace {

std::string read_text(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

struct Job {
  std::string what;     // "train_policy() at q1.tess:31:5"
  lang::SourcePos pos;  // of the call
  std::string name;     // "train_policy"
  lang::NativeFn fn;
  StageTraits traits;
  std::optional<CallArgs> args;
  int cores = 0;  // a training run's threads; 0: demos or an evaluation
  std::vector<std::shared_ptr<Job>> inputs;
  // --executor slurm: its value as promised once its job is submitted, that job and file; and
  // the promised inputs it was started on, queued behind their jobs.
  Value promise;
  PromisedInput promised;
  std::vector<PromisedInput> after;
  std::vector<std::shared_ptr<Job>> queued_behind;
  enum class State { Queued, Running, Done, Failed } state = State::Queued;
  pid_t pid = 0;
  int given = 0;     // cores it was started with
  int attempts = 0;  // workers started
  fs::path log;
  std::streamoff shown = 0;  // bytes of the log passed on
  Value result;
  std::string error;
  Clock::time_point started;
};

class Scheduler;

// The handle a stage call returns.
class PendingValue : public lang::Deferred {
 public:
  PendingValue(std::shared_ptr<Job> job, Scheduler* s) : job_(std::move(job)), scheduler_(s) {}
  Value resolve() const override;
  const std::shared_ptr<Job>& job() const { return job_; }
  // At the heap's end its objects go in any order: the job's values must not outlive them.
  void clear_children() override {
    job_->args.reset();
    job_->result = Value();
    job_->promise = Value();
  }

 private:
  std::shared_ptr<Job> job_;
  Scheduler* scheduler_;
};

const PendingValue* pending(const Value& v) {
  return v.type() == lang::Type::Native
             ? dynamic_cast<const PendingValue*>(v.as<lang::NativeObject>())
             : nullptr;
}

// Calls `f(value)` on each argument and each item of a list among them. A list is copied first:
// the script's own list keeps its values.
template <class F>
void each_argument(CallArgs& args, F f) {
  auto visit = [&](Value& v) {
    f(v);
    if (v.type() != lang::Type::List) return;
    v = lang::make_list(v.as<lang::ListObj>()->items);
    for (Value& item : v.as<lang::ListObj>()->items) f(item);
  };
  for (Value& v : args.positional()) visit(v);
  for (auto& kv : args.keywords()) visit(kv.second);
}

class Scheduler {
 public:
  explicit Scheduler(Interpreter& in) : in_(in) {
    const auto& o = in.options();
    slurm_ = o.executor == "slurm";
    cores_ = slurm_ ? 64 : o.jobs > 0 ? o.jobs : experiment::default_jobs();
    progress_ = isatty(2) && !std::getenv("TESS_NO_PROGRESS") && !std::getenv("TESSERA_GOLDEN");
  }
  // Workers left when the interpreter goes (a script error stopped it) are stopped.
  ~Scheduler() { stop_running(); }

  Value submit(Interpreter& in, CallArgs args, const lang::NativeFn& fn,
               const StageTraits& traits) {
    auto job = std::make_shared<Job>();
    job->name = args.function();
    job->what = job->name + "() at " + in.call_site();
    job->pos = in.call_pos();
    job->fn = fn;
    job->traits = traits;
    job->cores = traits.cores ? std::max(1, std::min(cores_, traits.cores(args))) : 0;
    each_argument(args, [&](Value& v) {
      if (const PendingValue* p = pending(v)) job->inputs.push_back(p->job());
    });
    if (job->inputs.empty())
      if (std::optional<Value> v = until_costly(in, args, fn)) return *v;
    job->args.emplace(std::move(args));
    // Named by this driver's pid too: two runs may share one --out.
    job->log = fs::path(in.options().out_dir) / "logs" /
               (std::to_string(getpid()) + "-" + std::to_string(jobs_.size() + 1) + "-" +
                job->name + ".log");
    jobs_.push_back(job);
    pump(false);
    return lang::make_native<PendingValue>(job, this);
  }

  Value wait(Job& job) {
    while (job.state == Job::State::Queued || job.state == Job::State::Running) pump(true);
    if (job.state == Job::State::Failed) {
      const Job& failed = culprit(job);
      throw lang::ErrorAt(failed.pos, failed.error);
    }
    return job.result;
  }

  // Waits for every call (the script's end), so that its stages are made even when nothing read
  // them, or until one fails: then the script stops as it would have at that call, and the
  // workers still running are stopped with the interpreter.
  void drain() {
    const Job* failed = nullptr;
    while (!failed) {
      bool waiting = false;
      for (auto& j : jobs_) {
        if (j->state == Job::State::Failed && !failed) failed = j.get();
        if (j->state == Job::State::Queued || j->state == Job::State::Running) waiting = true;
      }
      if (!waiting || failed) break;
      pump(true);
    }
    clear_line();
    if (!failed) {
      jobs_.clear();
      return;
    }
    failed = &culprit(*failed);
    const lang::ErrorAt e(failed->pos, failed->error);
    stop_running();  // a REPL goes on after the error: nothing of this input keeps running
    jobs_.clear();
    throw e;
  }

 private:
  // Runs fn up to its costly part, so that bad arguments are reported at the call; its value
  // when it finished without one (it was cheap), nothing when it stopped there.
  static std::optional<Value> until_costly(Interpreter& in, const CallArgs& args,
                                           const lang::NativeFn& fn) {
    struct Checking {
      Checking() { stage_worker_state().checking = true; }
      ~Checking() { stage_worker_state().checking = false; }
    } checking;
    try {
      CallArgs copy = args;
      return fn(in, copy);
    } catch (const ArgumentsChecked&) {
      return std::nullopt;
    }
  }

  // Stops the running workers (their cache entries stay unfinished; a rerun resumes them).
  void stop_running() {
    for (auto& j : jobs_)
      if (j->state == Job::State::Running) kill(-j->pid, SIGTERM);
    for (auto& j : jobs_)  // all at once: a Slurm worker first cancels its jobs
      if (j->state == Job::State::Running) {
        waitpid(j->pid, nullptr, 0);
        j->state = Job::State::Failed;
        j->error = j->name + "(): stopped: the script stopped before it was made";
      }
  }

  // The call whose failure j's is: a promised input it was queued behind that failed (which
  // cancels j's jobs), once those inputs are finished; else j.
  const Job& culprit(const Job& j) {
    for (const auto& input : j.queued_behind) {
      while (input->state == Job::State::Queued || input->state == Job::State::Running) pump(true);
      if (input->state == Job::State::Failed) return culprit(*input);
    }
    return j;
  }

  bool busy() const {
    for (const auto& j : jobs_)
      if (j->state == Job::State::Running) return true;
    return false;
  }

  // Starts what is ready and fits, then reaps one finished worker (waiting for one if `block`).
  void pump(bool block) {
    start_ready();
    if (!busy()) return;
    if (Interpreter::interrupt_requested && !interrupted_) {  // Ctrl-C: the workers stop too
      interrupted_ = true;
      for (auto& j : jobs_)
        if (j->state == Job::State::Running) kill(-j->pid, SIGINT);
    }
    // Polls rather than blocks in waitpid, to pass on the workers' messages as they come.
    for (int polls = 0;; ++polls) {
      int status = 0;
      const pid_t pid = waitpid(-1, &status, WNOHANG);
      if (pid > 0) {
        for (auto& j : jobs_)
          if (j->state == Job::State::Running && j->pid == pid) finished(*j, status);
        break;
      }
      for (auto& j : jobs_)
        if (j->state == Job::State::Running) show_log(*j, false);
      if (read_promises()) break;  // the calls reading them may start
      if (!block || pid < 0) break;
      if (polls % 10 == 0) draw();
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      if (Interpreter::interrupt_requested && !interrupted_) break;  // forward it first
    }
    start_ready();
    draw();
  }

  void start_ready() {
    bool waiting = false;  // a training run waits for cores
    for (size_t i = 0; i < jobs_.size(); ++i) {
      Job& j = *jobs_[i];
      if (j.state != Job::State::Queued) continue;
      bool ready = true;
      const bool on_promises = slurm_ && j.traits.takes_promises;
      for (const auto& input : j.inputs) {
        if (input->state == Job::State::Failed) {  // the input's failure is this one's too
          j.state = Job::State::Failed;
          j.error = input->error;
          j.pos = input->pos;
        }
        if (input->state != Job::State::Done && !(on_promises && !input->promise.is_nil()))
          ready = false;
      }
      if (!ready) continue;
      const int free = cores_ - used_;
      if (free <= 0) return;
      if (j.cores > 0) {  // a training run starts with all its threads' cores, in call order
        if (waiting || (used_ > 0 && j.cores > free)) {
          waiting = true;  // later calls that take any cores use the free ones meanwhile
          continue;
        }
        start(j, j.cores, j.cores);
      } else {
        // Demos and evaluations spread over worker processes: each may use every core, and
        // counts as one, so that stages running together keep the cores busy to the end.
        start(j, 1, cores_);
      }
    }
  }

  // Starts j in a worker that counts `cores` of the run's and may use `jobs` worker processes.
  void start(Job& j, int cores, int jobs) {
    // The handles among its arguments are made, or promised: it reads their values.
    each_argument(*j.args, [&j](Value& v) {
      const PendingValue* p = pending(v);
      if (!p) return;
      const std::shared_ptr<Job> input = p->job();
      if (input->state == Job::State::Done) {
        v = input->result;
        return;
      }
      j.after.push_back(input->promised);
      j.queued_behind.push_back(input);
      v = input->promise;
    });
    j.inputs.clear();
    fs::create_directories(j.log.parent_path());
    fs::remove(j.log.string() + ".error");
    fs::remove(promise_file(j));
    std::cout.flush();
    in_.out().flush();
    std::fflush(nullptr);
    const pid_t pid = fork();
    if (pid < 0) throw lang::Error(j.what + ": fork failed: " + std::strerror(errno));
    if (pid == 0) run_worker(j, jobs);
    setpgid(pid, pid);  // as the worker does: no race with a signal to its group
    j.pid = pid;
    j.shown = 0;
    j.given = cores;
    j.attempts += 1;
    j.started = Clock::now();
    j.state = Job::State::Running;
    used_ += cores;
  }

  [[noreturn]] void run_worker(Job& j, int jobs) {
    prctl(PR_SET_PDEATHSIG, SIGTERM);  // a killed driver takes its workers with it
    // Its own process group, with its workers: Ctrl-C reaches it once, from the driver (a second
    // SIGINT would end it at once).
    setpgid(0, 0);
    const int fd = open(j.log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      dup2(fd, 1);
      dup2(fd, 2);
      close(fd);
    }
    stage_worker_state().jobs = jobs;
    stage_worker_state().after = j.after;
    if (slurm_) {
      stage_worker_state().promise_file = promise_file(j).string();
      // Stopped by the driver: it cancels its cluster jobs (as on Ctrl-C) before it goes.
      std::signal(SIGTERM, [](int) { Interpreter::interrupt_requested = true; });
    }
    int code = 0;
    try {
      j.fn(in_, *j.args);
    } catch (const std::exception& e) {
      std::ofstream(j.log.string() + ".error") << e.what();
      code = 1;
    }
    std::cout.flush();
    in_.out().flush();
    std::fflush(nullptr);
    _exit(code);  // no exit handlers: they belong to the driver
  }

  void finished(Job& j, int status) {
    used_ -= j.given;
    show_log(j, true);
    fs::remove(promise_file(j));
    if (WIFEXITED(status) && WEXITSTATUS(status) == 0) {
      stage_worker_state().reading_back = true;
      try {
        j.result = j.fn(in_, *j.args);
        j.state = Job::State::Done;
      } catch (const std::exception& e) {
        j.error = e.what();
        j.state = Job::State::Failed;
      }
      stage_worker_state().reading_back = false;
      times_.push_back(std::chrono::duration<double>(Clock::now() - j.started).count());
      return;
    }
    if (WIFEXITED(status)) {
      j.error = read_text(j.log.string() + ".error");
      if (j.error.empty())
        j.error = j.name + "(): its worker exited with status " +
                  std::to_string(WEXITSTATUS(status)) + " (log: " + j.log.string() + ")";
      j.state = Job::State::Failed;
      return;
    }
    const int sig = WIFSIGNALED(status) ? WTERMSIG(status) : 0;
    const std::string how = "its worker " + std::to_string(j.pid) + " was killed by signal " +
                            std::to_string(sig) + " (" + strsignal(sig) + ")";
    if (j.attempts < 2 && !Interpreter::interrupt_requested) {
      clear_line();
      std::fprintf(stderr, "warning: %s: %s; it runs again in a new worker\n", j.what.c_str(),
                   how.c_str());
      j.state = Job::State::Queued;
      return;
    }
    j.error = j.name + "(): " + how + ", twice (log: " + j.log.string() + ")";
    j.state = Job::State::Failed;
  }

  static fs::path promise_file(const Job& j) { return j.log.string() + ".promise"; }

  // The promises the running workers have written since the last look (a job id, then the
  // stage spec of the value): true when there are new ones.
  bool read_promises() {
    if (!slurm_) return false;
    bool any = false;
    for (auto& j : jobs_) {
      if (j->state != Job::State::Running || !j->traits.promise || !j->promise.is_nil()) continue;
      const fs::path file = promise_file(*j);
      if (!fs::exists(file)) continue;
      const std::string text = read_text(file);
      const auto newline = text.find('\n');
      try {
        if (newline == std::string::npos) throw std::runtime_error("no job id");
        const experiment::Stage stage =
            experiment::stage_from_spec(text.substr(newline + 1), file.string());
        j->promise = j->traits.promise(stage, *j->args);
        j->promised = {text.substr(0, newline), stage};
        any = true;
      } catch (const std::exception& e) {  // the calls reading it wait until it is made
        j->traits.promise = nullptr;
        clear_line();
        std::fprintf(stderr, "warning: %s: its promise '%s' cannot be read: %s\n", j->what.c_str(),
                     file.c_str(), e.what());
      }
    }
    return any;
  }

  // A worker's messages, passed on a whole line at a time (so that workers running together
  // mix only lines), and what is left of them when it ends (`all`).
  void show_log(Job& j, bool all) {
    std::ifstream in(j.log, std::ios::binary);
    in.seekg(j.shown);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (!all) text.erase(text.rfind('\n') == std::string::npos ? 0 : text.rfind('\n') + 1);
    if (text.empty()) return;
    j.shown += static_cast<std::streamoff>(text.size());
    clear_line();
    std::fputs(text.c_str(), stderr);
    if (text.back() != '\n') std::fputc('\n', stderr);
  }

  void clear_line() {
    if (drawn_) std::fputs("\r\033[K", stderr);
    drawn_ = false;
  }

  // On a terminal: the calls done, running and queued, the time so far, the calls made per
  // minute, and an estimate of the time left from the mean time of the calls made.
  void draw() {
    if (!progress_) return;
    int done = 0, running = 0, queued = 0;
    std::string names;
    for (const auto& j : jobs_) {
      if (j->state == Job::State::Done || j->state == Job::State::Failed) ++done;
      if (j->state == Job::State::Queued) ++queued;
      if (j->state == Job::State::Running) {
        ++running;
        names += (names.empty() ? "" : ", ") + j->name;
      }
    }
    const double elapsed = std::chrono::duration<double>(Clock::now() - begun_).count();
    std::string left;
    if (!times_.empty()) {  // the rate at which workers have made stages so far
      char rate[48];
      std::snprintf(rate, sizeof rate, ", %.1f made/min",
                    60.0 * static_cast<double>(times_.size()) / std::max(1.0, elapsed));
      left = rate;
    }
    if (!times_.empty() && running + queued > 0) {
      double mean = 0;
      for (double t : times_) mean += t;
      mean /= static_cast<double>(times_.size());
      const double parallel = std::max(1, running);
      left += ", about " + std::to_string(static_cast<int>(mean * (running + queued) / parallel)) +
              " s left";
    }
    std::fprintf(stderr, "\r\033[Kstages: %d done, %d running (%s), %d queued, %.0f s%s", done,
                 running, names.c_str(), queued, elapsed, left.c_str());
    drawn_ = true;
  }

  Interpreter& in_;
  std::vector<std::shared_ptr<Job>> jobs_;
  int cores_ = 1, used_ = 0;
  bool slurm_ = false;
  bool progress_ = false, drawn_ = false, interrupted_ = false;
  std::vector<double> times_;
  Clock::time_point begun_ = Clock::now();
};

Value PendingValue::resolve() const { return scheduler_->wait(*job_); }

}  // namespace

class StageCalls {
 public:
  std::unique_ptr<Scheduler> scheduler;  // made on the first call that becomes a handle
  std::shared_ptr<StagePlan> plan;       // tessera plan: made on the first call
};

std::shared_ptr<StageCalls> stage_calls() { return std::make_shared<StageCalls>(); }

void define_stage_builtin(Interpreter& in, const std::shared_ptr<StageCalls>& calls,
                          const std::string& group, const std::string& signature, std::string doc,
                          lang::NativeFn fn, StageTraits traits) {
  lang::Builtin b;
  b.name = signature.substr(0, signature.find('('));
  b.signature = signature;
  b.doc = std::move(doc);
  b.group = group;
  b.takes_deferred = true;
  b.fn = [fn, traits, calls](Interpreter& in, CallArgs& args) -> Value {
    const std::string& executor = in.options().executor;
    if (executor == "plan" || executor == "calibrate") {
      if (!calls->plan) {
        calls->plan = make_stage_plan(in);
        if (executor == "plan") in.at_end([calls] { print_plan(*calls->plan); });
      }
      return plan_call(*calls->plan, in, args, fn);
    }
    const StageWorkerState& state = stage_worker_state();
    if (in.options().executor == "inline" || state.jobs > 0 || state.reading_back) {
      each_argument(args, [](Value& v) { v = lang::settle(v); });
      return fn(in, args);
    }
    if (!calls->scheduler) {
      calls->scheduler = std::make_unique<Scheduler>(in);
      in.at_end([calls] { calls->scheduler->drain(); });
    }
    return calls->scheduler->submit(in, args, fn, traits);
  };
  in.define(std::move(b));
}

}  // namespace tess::runtime
