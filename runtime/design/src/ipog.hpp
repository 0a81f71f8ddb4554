// Internal: IPOG (in-parameter-order) construction of a covering array honouring constraints.
#pragma once

#include <vector>

#include "coverage_table.hpp"
#include "tess/design/rng.hpp"

namespace tess::design {

// Grows `rows` (whose first `fixed` rows are forced and already counted in `table`) until every
// required t-tuple is covered; every row ends full and valid. Throws DesignError when `limit`
// ends the search first.
void ipog(const Space& s, CoverageTable& table, std::vector<Tuple>& rows, size_t fixed, Rng& rng,
          const SearchLimit& limit);

}  // namespace tess::design
