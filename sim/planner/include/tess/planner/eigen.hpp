// Eigen for the planner. GCC 12 reports false -Wmaybe-uninitialized warnings inside its own
// AVX-512 intrinsics when Eigen's packet code is inlined; clang would not know the name.
#pragma once
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <Eigen/Dense>
#include <Eigen/Geometry>
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
