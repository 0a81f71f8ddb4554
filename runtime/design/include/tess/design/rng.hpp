// The designs' random source is the shared generator.
#pragma once
#include "tess/base/rng.hpp"

namespace tess::design {
using base::Rng;
}  // namespace tess::design
