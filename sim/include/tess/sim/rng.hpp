// The simulator's random source for layout sampling is the shared generator.
#pragma once
#include "tess/base/rng.hpp"

namespace tess::sim {
using base::Rng;
}  // namespace tess::sim
