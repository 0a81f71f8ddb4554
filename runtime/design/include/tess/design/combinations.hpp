// The t-subsets of n columns in lexicographic order: the factor combinations a strength-t
// design must cover.
#pragma once

#include <vector>

namespace tess::design {

std::vector<std::vector<int>> combinations(int n, int t);

}  // namespace tess::design
