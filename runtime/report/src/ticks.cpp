// Round tick values and their labels.
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "tess/report/axes.hpp"

namespace tess::report {

std::vector<double> nice_ticks(double lo, double hi, int target, bool integer) {
  if (!std::isfinite(lo) || !std::isfinite(hi) || lo > hi) {
    throw std::invalid_argument("nice_ticks: bad range [" + std::to_string(lo) + ", " +
                                std::to_string(hi) + "]");
  }
  if (target < 2) target = 2;
  if (hi - lo < 1e-12 * std::max(1.0, std::fabs(lo))) {
    // A single value: open a range around it.
    const double half = std::max(integer ? 1.0 : 0.5, std::fabs(lo) * 0.1);
    lo -= half;
    hi += half;
  }
  const double raw = (hi - lo) / (target - 1);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = 10 * mag;
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0}) {
    if (integer && m == 2.5) continue;
    if (m * mag >= raw * (1 - 1e-9)) {
      step = m * mag;
      break;
    }
  }
  if (integer) step = std::max(1.0, std::round(step));
  const long first = static_cast<long>(std::floor(lo / step + 1e-9));
  const long last = static_cast<long>(std::ceil(hi / step - 1e-9));
  std::vector<double> ticks;
  for (long i = first; i <= last; ++i) {
    // Snap away floating noise such as 0.30000000000000004.
    const double v = std::round(i * step / (step * 1e-9)) * (step * 1e-9);
    ticks.push_back(v == 0 ? 0.0 : v);
  }
  return ticks;
}

std::string tick_label(double value, double step) {
  int decimals = 0;
  step = std::fabs(step);
  if (step > 0 && std::isfinite(step)) {
    while (decimals < 6) {
      const double scaled = step * std::pow(10.0, decimals);
      if (std::fabs(scaled - std::round(scaled)) < 1e-6 * std::max(1.0, scaled)) break;
      ++decimals;
    }
  }
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, value);
  std::string s = buf;
  if (s.find_first_not_of("-0.") == std::string::npos && s[0] == '-') s.erase(0, 1);
  return s;
}

}  // namespace tess::report
