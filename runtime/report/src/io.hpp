// Atomic file writes and the input checks every plot shares.
#pragma once
#include <string>
#include <vector>

#include "tess/report/axes.hpp"

namespace tess::report::detail {

// Writes bytes to a temporary name beside path, then renames it over path.
void write_file_atomic(const std::string& path, const std::string& bytes);

// Throws std::invalid_argument("<where>: <what>[i] is NaN" / "... is infinite") for the first
// bad value; NaN passes when allow_nan.
void check_finite(const std::string& where, const std::string& what,
                  const std::vector<double>& values, bool allow_nan);
void check_size(const std::string& where, int width, int height);
// Size in range, and a fixed y range (when given) finite and not empty.
void check_frame(const std::string& where, const Frame& frame);

[[noreturn]] void fail(const std::string& where, const std::string& message);

}  // namespace tess::report::detail
