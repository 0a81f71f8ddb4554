// The runtime's light half: it links only the interpreter and the design library, so that the
// tessera executable can start without loading the simulator, network or dataset libraries.
#include "tess/runtime/advisor_value.hpp"
#include "tess/runtime/design_value.hpp"
#include "tess/runtime/install.hpp"
#include "tess/runtime/space_value.hpp"

namespace tess::runtime {

void install_light(lang::Interpreter& in) {
  in.set_space_maker(make_space);
  define_space_builtins(in);
  define_design_builtins(in);
  define_advisor_builtins(in);
}

}  // namespace tess::runtime
