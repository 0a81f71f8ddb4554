// The hash as text.
#include "tess/base/fnv1a.hpp"

#include <cstdio>

namespace tess::base {

std::string Fnv1a::hex() const {
  char out[17];
  std::snprintf(out, sizeof out, "%016llx", static_cast<unsigned long long>(h_));
  return out;
}

}  // namespace tess::base
