// The runtime, installed so that its heavy half loads on first use. The executable links only
// the interpreter and the design library; the simulator, renderer, planner, network, dataset and
// plotting libraries live in a module (tessera_runtime.so beside the executable) that the first
// call of one of its builtins opens. Until then each of those builtins is a stub with its real
// signature and doc, so `check`, `docs`, `:help` and completion see every builtin.
#pragma once

#include <string>

#include "tess/lang/interpreter.hpp"

namespace tess::cli {

void install_lazy_runtime(lang::Interpreter& in, std::string module_path);

// `tessera stage SPEC`: runs one stage from its spec file in the module. Throws what it throws.
void run_stage(const std::string& module_path, const std::string& spec, const std::string& out_dir,
               int jobs);

}  // namespace tess::cli
