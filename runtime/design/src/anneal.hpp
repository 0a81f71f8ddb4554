// Internal: shrink a covering array by simulated annealing, one row at a time.
#pragma once

#include <vector>

#include "coverage_table.hpp"
#include "tess/design/rng.hpp"

namespace tess::design {

struct AnnealLimits {
  size_t lower_bound = 1;  // stop at this many rows (a proven minimum)
  long patience = 100000;  // moves allowed to repair the array after each row removal
};

// `rows` covers every required tuple of `table` (which counts them); rows[0..fixed) stay as they
// are. On return `rows` is the smallest complete array found. Returns true when the time
// bound, not the move budget, ended the search; throws DesignError on Ctrl-C.
bool anneal(const Space& s, CoverageTable& table, std::vector<Tuple>& rows, size_t fixed,
            const AnnealLimits& limits, const SearchLimit& limit, Rng& rng);

}  // namespace tess::design
