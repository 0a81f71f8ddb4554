// SplitMix64, the one mixing step every derived seed is built from.
#pragma once
#include <cstdint>

namespace tess::base {

// 2^64 / golden ratio: SplitMix64's increment.
inline constexpr std::uint64_t kGoldenGamma = 0x9E3779B97F4A7C15ull;

// One SplitMix64 step: a well-mixed 64-bit value per input, no state. The k-th output of a
// SplitMix64 generator seeded with s is splitmix64(s + (k - 1) * kGoldenGamma).
constexpr std::uint64_t splitmix64(std::uint64_t x) {
  x += kGoldenGamma;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

}  // namespace tess::base
