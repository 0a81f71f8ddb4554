// Everything the runtime adds to an interpreter.
#include "tess/runtime/install.hpp"

#include "tess/runtime/advisor_results.hpp"
#include "tess/runtime/dataset_value.hpp"
#include "tess/runtime/policy_value.hpp"
#include "tess/runtime/result_value.hpp"
#include "tess/runtime/task_value.hpp"

namespace tess::runtime {

void install_heavy(lang::Interpreter& in) {
  define_task_builtins(in);
  const auto calls = stage_calls();  // one scheduler for the stage calls of this interpreter
  define_dataset_builtins(in, calls);
  define_policy_builtins(in, calls);
  define_result_builtins(in, calls);
  define_save_load_builtins(in);
  define_report_builtins(in);
  define_fit_builtins(in);
  define_model_save_load(in);
}

void install(lang::Interpreter& in) {
  install_light(in);
  install_heavy(in);
}

}  // namespace tess::runtime
