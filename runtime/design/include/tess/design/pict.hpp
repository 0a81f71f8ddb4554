// Reads Microsoft PICT model files into spaces: parameters, IF/THEN/ELSE constraints and
// invariants with = <> < <= > >=, IN {...}, NOT, AND, OR and parentheses.
#pragma once

#include <string>

#include "tess/design/space.hpp"

namespace tess::design {

// Errors read "FILE:LINE:COL: message". Values may carry PICT's aliases (a | b: the first
// names the level), negative marks (~a) and weights (a (3)), which are accepted and dropped.
// Value literals match levels case-insensitively, as PICT does by default.
Space parse_pict(const std::string& text, const std::string& filename = "model.pict");
Space read_pict(const std::string& path);

}  // namespace tess::design
