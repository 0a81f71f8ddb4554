// Property tests: covering arrays of many random spaces (levels 2-7, 2-12 factors, random !=
// and implication constraints, strengths 1-3) checked by the independent brute-force checker.
#include <gtest/gtest.h>

#include "design_checker.hpp"
#include "space_fixtures.hpp"
#include "tess/design/basic.hpp"
#include "tess/design/covering.hpp"
#include "tess/design/orthogonal.hpp"

using namespace tess::design;
using namespace tess::design::testing;

namespace {

long product(const Space& s) {
  long p = 1;
  for (const Factor& f : s.factors) p *= static_cast<long>(f.levels.size());
  return p;
}

}  // namespace

TEST(DesignProperty, RandomSpacesAreCoveredExactly) {
  Rng rng(2024);
  int checked = 0, constrained = 0;
  for (int trial = 0; trial < 60; ++trial) {
    int k = 2 + static_cast<int>(rng.below(11));
    Space s = random_space(rng, k, 4);
    bool brute = product(s) <= 60000;
    if (!brute) s.constraints.clear();  // too many tuples to enumerate: check the plain case
    if (!extendable(s, Tuple(k, kUnset))) continue;
    int t = 1 + static_cast<int>(rng.below(std::min(3, k)));
    CoveringOptions o;
    o.strength = t;
    o.seed = trial;
    o.patience = 20000;
    CoveringResult r = covering_report(s, o);
    long required = 0;
    ASSERT_TRUE(covers(r.design, t, brute, &required))
        << "trial " << trial << " k " << k << " t " << t;
    if (brute) {
      EXPECT_EQ(r.required, required) << "trial " << trial;
      EXPECT_EQ(r.design.size() <= full(s).size(), true);
    }
    constrained += !s.constraints.empty();
    ++checked;
  }
  EXPECT_GE(checked, 50);
  EXPECT_GE(constrained, 20);
}

TEST(DesignProperty, IncludedRowsSurviveInRandomSpaces) {
  Rng rng(77);
  for (int trial = 0; trial < 15; ++trial) {
    Space s = random_space(rng, 3 + static_cast<int>(rng.below(5)), 3);
    std::vector<Tuple> valid = all_valid(s);
    if (valid.size() < 3) continue;
    CoveringOptions o;
    o.strength = 2;
    o.seed = trial;
    o.patience = 10000;
    o.include = {valid[rng.below(valid.size())], valid[rng.below(valid.size())]};
    Design d = covering(s, o);
    EXPECT_EQ(d.rows[0], o.include[0]);
    if (o.include[1] != o.include[0]) {
      EXPECT_EQ(d.rows[1], o.include[1]);
    }
    EXPECT_TRUE(covers(d, 2, true)) << "trial " << trial;
  }
}

TEST(DesignProperty, OrthogonalArraysOfRandomMixedSpacesCover) {
  Rng rng(5);
  for (int trial = 0; trial < 30; ++trial) {
    std::vector<int> sizes;
    int k = 3 + static_cast<int>(rng.below(6));
    for (int f = 0; f < k; ++f) sizes.push_back(2 + static_cast<int>(rng.below(6)));
    Design d = orthogonal(grid(sizes), 2);
    bool exact = d.notes.empty() || d.notes.back().find("balance lost") == std::string::npos;
    EXPECT_TRUE(orthogonal_ok(d, 2, exact)) << "trial " << trial;
  }
}
