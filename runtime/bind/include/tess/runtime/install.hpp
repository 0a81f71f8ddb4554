// Wires the runtime's modules into an interpreter: `space` blocks and the builtins scripts call.
#pragma once

#include "tess/lang/interpreter.hpp"

namespace tess::runtime {

// Spaces and designs: the builtins that need no simulator, network, dataset or plotting library.
void install_light(lang::Interpreter& in);
// Everything else: tasks, demos, policies, results, save/load and reports.
void install_heavy(lang::Interpreter& in);
// Both.
void install(lang::Interpreter& in);

}  // namespace tess::runtime
