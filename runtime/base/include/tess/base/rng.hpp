// The explicit random source for layouts, planner jitter, designs, weight init, data order and
// flow noise: raw mt19937_64 bits with our own conversions, because std distributions differ
// across standard libraries.
#pragma once
#include <cstdint>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "tess/base/seed.hpp"

namespace tess::base {

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}

  std::uint64_t bits() { return engine_(); }

  // Uniform in [0, 1) from the top 53 bits of one draw.
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

  // Uniform integer in [0, n) by rejection (no modulo bias); n <= 1 gives 0 without a draw.
  std::uint64_t below(std::uint64_t n);

  // engine() % n: slightly biased for large n. The policy's data order and test inputs were
  // drawn this way; it is kept so their streams stay the same.
  std::uint64_t below_modulo(std::uint64_t n) { return engine_() % n; }

  // Standard normal by Box-Muller, caching the second value.
  double normal();

  // A new independent stream, so that sub-tasks do not perturb each other's draws.
  Rng split() { return Rng(engine_() ^ kGoldenGamma); }

  // Fisher-Yates, last element first.
  template <class T>
  void shuffle(std::vector<T>& v) {
    for (std::size_t i = v.size(); i > 1; --i) std::swap(v[i - 1], v[below(i)]);
  }
  // A uniformly random permutation of 0..n-1 (the shuffle of 0..n-1).
  std::vector<int> permutation(int n);

  // The whole state as text: the engine's words, then the cached normal (its bits), so that a
  // stream saved in a training checkpoint continues with exactly the draws it would have made.
  std::string state() const;
  // Restores a state() string; throws std::invalid_argument when it is not one.
  void set_state(const std::string& s);

 private:
  std::mt19937_64 engine_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace tess::base
