// tessera_runtime.so: the runtime's heavy half, opened by the executable on first use. Its
// references to the interpreter and the design library resolve to the executable's copies, so
// values made on either side of the boundary are one kind.
#include "tess/runtime/install.hpp"

extern "C" __attribute__((visibility("default"))) void tessera_install_heavy(
    tess::lang::Interpreter& in) {
  tess::runtime::install_heavy(in);
}
