// recommend(): the training tuples that maximise predicted OOD success under the space's
// constraints, alone or beside tuples already collected.
#pragma once

#include <cstdint>
#include <vector>

#include "tess/design/coverage_model.hpp"

namespace tess::design {

struct RecommendOptions {
  size_t budget = 8;
  const CoverageModel* model = nullptr;  // null: the seen-pair prior
  std::vector<Tuple> given;              // collected already: never returned, counted as training
  uint64_t seed = 0;
  int restarts = 2;  // random starts searched beside the greedy one
};

struct Recommendation {
  Design design;             // the budget new tuples, first factor slowest
  double predicted_ood = 0;  // mean predicted success over the tuples outside given + design
  double given_ood = 0;      // the same for the given tuples alone (NaN without given)
};

// Greedy construction, then first-improvement swaps of one chosen tuple for one other, from
// the greedy start and from `restarts` random starts; the best set wins. Only valid tuples are
// candidates. Same options, same design. Throws DesignError when the budget exceeds the valid
// tuples outside `given`, or a given row is not a valid tuple of the space.
Recommendation recommend(const Space& s, const RecommendOptions& options);

}  // namespace tess::design
