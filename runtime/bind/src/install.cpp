// Everything the runtime adds to an interpreter.
#include "tess/runtime/install.hpp"

#include "tess/runtime/advisor_value.hpp"
#include "tess/runtime/dataset_value.hpp"
#include "tess/runtime/design_value.hpp"
#include "tess/runtime/policy_value.hpp"
#include "tess/runtime/result_value.hpp"
#include "tess/runtime/space_value.hpp"
#include "tess/runtime/task_value.hpp"

namespace tess::runtime {

void install(lang::Interpreter& in) {
  in.set_space_maker(make_space);
  define_space_builtins(in);
  define_design_builtins(in);
  define_task_builtins(in);
  define_dataset_builtins(in);
  define_policy_builtins(in);
  define_result_builtins(in);
  define_save_load_builtins(in);
  define_report_builtins(in);
  define_advisor_builtins(in);
  define_model_save_load(in);
}

}  // namespace tess::runtime
