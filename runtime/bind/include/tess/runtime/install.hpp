// Wires the runtime's modules into an interpreter: `space` blocks and the builtins scripts call.
#pragma once

#include "tess/lang/interpreter.hpp"

namespace tess::runtime {

void install(lang::Interpreter& in);

}  // namespace tess::runtime
