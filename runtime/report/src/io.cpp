// Atomic writes (temporary file + rename) and shared input checks.
#include "io.hpp"

#include <cmath>
#include <stdexcept>

#include "tess/base/atomic_file.hpp"

namespace tess::report::detail {

void write_file_atomic(const std::string& path, const std::string& bytes) {
  if (path.empty()) throw std::invalid_argument("report: empty output path");
  try {
    base::write_file_atomic(path, bytes);
  } catch (const base::AtomicWriteError& e) {
    throw std::runtime_error("cannot write '" + path + "': " + e.reason);
  }
}

void fail(const std::string& where, const std::string& message) {
  throw std::invalid_argument(where + ": " + message);
}

void check_finite(const std::string& where, const std::string& what,
                  const std::vector<double>& values, bool allow_nan) {
  for (size_t i = 0; i < values.size(); ++i) {
    const double v = values[i];
    if (std::isnan(v) && !allow_nan) {
      fail(where, what + "[" + std::to_string(i) + "] is NaN");
    }
    if (std::isinf(v)) fail(where, what + "[" + std::to_string(i) + "] is infinite");
  }
}

void check_size(const std::string& where, int width, int height) {
  if (width < 200 || height < 150 || width > 8000 || height > 8000) {
    fail(where, "image size " + std::to_string(width) + "x" + std::to_string(height) +
                    " is outside 200x150 .. 8000x8000");
  }
}

void check_frame(const std::string& where, const Frame& f) {
  check_size(where, f.width, f.height);
  if ((f.y_min && !std::isfinite(*f.y_min)) || (f.y_max && !std::isfinite(*f.y_max)) ||
      (f.y_min && f.y_max && *f.y_min >= *f.y_max)) {
    fail(where, "fixed y range is empty or not finite");
  }
}

}  // namespace tess::report::detail
