// The policy's random source (weight init, data order, flow noise, time sampling) is the shared
// generator; the policy's bounded draws use its below_modulo, which its streams were made with.
#pragma once
#include "tess/base/rng.hpp"

namespace tess::nn {
using base::Rng;
}  // namespace tess::nn
