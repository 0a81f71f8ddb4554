// Stages as handles: demos, train_policy, finetune and evaluate return at once with a Deferred
// value, and their work runs in forked worker processes while the script goes on. The script
// waits only where it reads a value (a field, print, report, a comparison).
//
// A call's work starts as soon as the handles among its arguments are made and cores are free:
// the run's --jobs N cores are shared among the calls that are ready, in call order. A training
// run takes its `threads` (and waits until they are free, while later calls may use the free
// cores); demos and evaluations count as one core each and spread over --jobs worker processes,
// so that the cores stay busy when fewer stages than cores are left.
//
// The worker runs the builtin itself, which makes its cache entries; the handle's value is then
// the same builtin run in the driver, which finds them made. A stage's bytes depend only on its
// inputs, so the results are those of running the calls one by one, in any order they finish.
// A worker's messages go to <out>/logs/PID-N-NAME.log and are passed on, whole lines at a time,
// as they come. A call's arguments are checked when it is made, unless they hold handles; a
// failure found later is reported where the value is read (or at the script's end), at the
// position of the call that made it. A worker killed by a signal runs again once; Ctrl-C reaches
// the workers through the driver.
//
// Under --executor slurm a call that reads another call's value need not wait for it to be made:
// once the job making that value is submitted, its worker tells the driver the value's promise
// (the file it will be, and what is known of it before), and the calls reading it are submitted
// at once, queued behind that job (sbatch --dependency=afterok).
#pragma once
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "tess/experiment/stage.hpp"
#include "tess/lang/interpreter.hpp"

namespace tess::experiment {
struct Stage;
}

namespace tess::runtime {

// The cores a call takes, from its arguments; 0: one, its work spread over --jobs workers.
using CoresOf = std::function<int(const lang::CallArgs&)>;

// The stage calls of one interpreter: made once, given to each define_stage_builtin.
class StageCalls;
std::shared_ptr<StageCalls> stage_calls();

// What the scheduler knows of a stage builtin's calls besides their function.
struct StageTraits {
  CoresOf cores = {};  // empty: 0
  // --executor slurm: the value a call promises once the job making it is submitted, from that
  // job's stage and the call's arguments. Empty: its calls promise nothing.
  std::function<lang::Value(const experiment::Stage&, const lang::CallArgs&)> promise = {};
  // Whether its calls may be submitted on their inputs' promises.
  bool takes_promises = false;
};

// Defines a builtin whose calls become handles as above (unless --executor inline); in a worker,
// and with --executor inline, it is `fn` itself.
void define_stage_builtin(lang::Interpreter& in, const std::shared_ptr<StageCalls>& calls,
                          const std::string& group, const std::string& signature, std::string doc,
                          lang::NativeFn fn, StageTraits traits = {});

// A promised input of a call running in a worker: the job making it, and its stage.
struct PromisedInput {
  std::string job;
  experiment::Stage stage;
};

// In a worker: the worker processes its stage may use (0: the run's --jobs). In the driver,
// while a finished call is read back: its worker logged its stages already; while a call's
// arguments are checked before it becomes a handle: stage_context() throws ArgumentsChecked.
// Under --executor slurm, in a worker: the promised inputs its jobs are queued behind, and the
// file its own promise goes to.
struct StageWorkerState {
  int jobs = 0;
  bool reading_back = false;
  bool checking = false;
  bool planning = false;  // tessera plan: stage_context() makes a dry-run context
  std::vector<PromisedInput> after;
  std::string promise_file;
};
StageWorkerState& stage_worker_state();

// Thrown through the builtin (it is no std::exception) once its arguments are checked.
struct ArgumentsChecked {};

}  // namespace tess::runtime
