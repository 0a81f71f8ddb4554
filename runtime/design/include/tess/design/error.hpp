// The one exception type designs throw, and the name suggestions their messages offer.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace tess::design {

// A user-facing failure: the message names the factor, level or row and says what to try.
class DesignError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The candidate closest to `name` by edit distance, or "" when none is plausibly meant.
std::string closest_name(const std::string& name, const std::vector<std::string>& candidates);

// " (did you mean 'x'?)" or "" — appended to unknown-name messages.
std::string did_you_mean(const std::string& name, const std::vector<std::string>& candidates);

}  // namespace tess::design
