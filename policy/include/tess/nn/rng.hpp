// Explicit random source for weight init, data order, flow noise and time sampling.
// std distributions differ across libstdc++ versions, so the conversions are our own.
#pragma once
#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>

namespace tess::nn {

class Rng {
 public:
  explicit Rng(uint64_t seed) : engine_(seed) {}

  // Uniform in [0, 1) from the top 53 bits of one draw.
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }

  // Uniform integer in [0, n); the modulo bias is negligible for n << 2^64.
  uint64_t below(uint64_t n) { return engine_() % n; }

  // Standard normal by Box-Muller, caching the second value.
  double normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u1 = uniform(), u2 = uniform();
    if (u1 < 1e-300) u1 = 1e-300;
    const double r = std::sqrt(-2.0 * std::log(u1));
    const double a = 6.283185307179586 * u2;
    spare_ = r * std::sin(a);
    has_spare_ = true;
    return r * std::cos(a);
  }

  // A new independent stream, so that sub-tasks do not perturb each other's draws.
  Rng split() { return Rng(engine_() ^ 0x9E3779B97F4A7C15ull); }

  // The whole state as text: the engine's words, then the cached normal (its bits), so that a
  // stream saved in a training checkpoint continues with exactly the draws it would have made.
  std::string state() const {
    uint64_t spare_bits;
    std::memcpy(&spare_bits, &spare_, sizeof spare_bits);
    std::ostringstream out;
    out << engine_ << ' ' << (has_spare_ ? 1 : 0) << ' ' << spare_bits;
    return out.str();
  }

  // Restores a state() string; throws std::invalid_argument when it is not one.
  void set_state(const std::string& s) {
    std::istringstream in(s);
    std::mt19937_64 engine;
    int has_spare = -1;
    uint64_t spare_bits = 0;
    in >> engine >> has_spare >> spare_bits;
    if (!in || (has_spare != 0 && has_spare != 1) || !(in >> std::ws).eof())
      throw std::invalid_argument("malformed random-generator state");
    engine_ = engine;
    has_spare_ = has_spare == 1;
    std::memcpy(&spare_, &spare_bits, sizeof spare_);
  }

 private:
  std::mt19937_64 engine_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace tess::nn
