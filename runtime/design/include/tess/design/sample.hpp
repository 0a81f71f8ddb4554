// Random designs: plain or marginal-covering samples, and the paper's CovK training sets.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "tess/design/design.hpp"

namespace tess::design {

enum class SampleCover { Marginals, None };

// "marginals" or "none"; anything else is an error naming the allowed values.
SampleCover parse_sample_cover(const std::string& text);

// n distinct valid tuples. With Marginals every level that some valid tuple uses appears at
// least once: uniform over such sets when rejection finds one, else a greedy construction.
Design sample(const Space& s, size_t n, SampleCover cover = SampleCover::Marginals,
              uint64_t seed = 0);

// `size` distinct valid tuples whose projection on the two named factors takes exactly
// `distinct` values, those pairs spread over both factors' levels and used equally often, and
// every other factor and factor pair as balanced as possible: Cov4/6/9/12 of the paper's Q3.
Design cover_pairs(const Space& s, const std::vector<std::string>& factors, size_t distinct,
                   size_t size, uint64_t seed = 0);

}  // namespace tess::design
