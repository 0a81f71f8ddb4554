// tessera_runtime.so: the runtime's heavy half, opened by the executable on first use. Its
// references to the interpreter and the design library resolve to the executable's copies, so
// values made on either side of the boundary are one kind.
#include "tess/experiment/stage.hpp"
#include "tess/lang/interpreter.hpp"
#include "tess/runtime/install.hpp"

extern "C" __attribute__((visibility("default"))) void tessera_install_heavy(
    tess::lang::Interpreter& in) {
  tess::runtime::install_heavy(in);
}

// One stage from its spec file (`tessera stage SPEC`, the worker command of cluster executors).
extern "C" __attribute__((visibility("default"))) void tessera_run_stage(const std::string& spec,
                                                                         const std::string& out_dir,
                                                                         int jobs) {
  tess::experiment::StageContext context;
  context.out_dir = out_dir;
  context.jobs = jobs;
  context.interrupt = &tess::lang::Interpreter::interrupt_requested;
  tess::experiment::run_locked(tess::experiment::read_spec(spec), context);
}
