// Eigen, included through here by every library that uses it (Dense includes Geometry too).
// GCC 12 reports false -Wmaybe-uninitialized warnings inside its own AVX-512 intrinsics when
// Eigen's packet code is inlined (clang has no such warning, and would warn about the unknown
// name). A target that includes this links Eigen3::Eigen itself.
#pragma once
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <Eigen/Dense>
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
