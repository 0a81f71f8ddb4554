// How far a training design is from a test design: which t-tuples of each test tuple training
// saw (the paper's seen-pair count), and Proposition 1's marginal and compositional shift terms.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "tess/design/design.hpp"

namespace tess::design {

struct TupleCoverage {
  Tuple tuple;                  // a test tuple
  bool in_train = false;        // the whole tuple is a training tuple (in distribution)
  int seen = 0;                 // how many of its t-tuples train contains: the seen-pair count
  std::vector<bool> seen_each;  // per factor subset, in CoverageReport::subsets order
};

struct SubsetTotal {
  std::vector<int> factors;  // a t-subset of factor indices
  long test_tuples = 0;      // distinct level combinations of the test set on these factors
  long seen = 0;             // of those, how many train contains
  long test_rows_seen = 0;   // test tuples whose combination on these factors train contains
};

struct CoverageReport {
  std::shared_ptr<const Space> space;
  int strength = 2;
  std::vector<std::vector<int>> subsets;  // every t-subset of factors, lexicographic
  std::vector<TupleCoverage> rows;        // one per test tuple, in test order
  std::vector<SubsetTotal> totals;        // one per subset
  std::vector<long> histogram;            // histogram[c]: test tuples with seen == c
};

CoverageReport coverage(const Design& train, const Design& test, int strength = 2);

struct FactorShift {
  int factor = 0;
  std::string name;
  double marginal = 0;       // ||q(l_i) - p(l_i)||_1, in [0, 2]
  double compositional = 0;  // E_{l_i ~ p} ||q(l_-i | l_i) - p(l_-i | l_i)||_1, in [0, 2]
  int unsupported = 0;       // levels with p(l_i) > 0 and q(l_i) = 0 (see shift())
};

struct ShiftReport {
  std::shared_ptr<const Space> space;
  std::vector<FactorShift> factors;
};

// p uniform on train's tuples, q uniform on test's. Where q(l_i) = 0 the conditional
// q(l_-i | l_i) is undefined; Proposition 1's decomposition holds for any choice there, and
// we take p(l_-i | l_i), the choice giving the smallest bound: that level's missing support
// is already paid in the marginal term, and `unsupported` counts such levels.
ShiftReport shift(const Design& train, const Design& test);

}  // namespace tess::design
