// covering(): strength, constraints, include rows, determinism, known optimal sizes, errors.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <limits>

#include "design_checker.hpp"
#include "space_fixtures.hpp"
#include "tess/design/covering.hpp"

using namespace tess::design;
using namespace tess::design::testing;

namespace {

CoveringOptions strength(int t, uint64_t seed = 0) {
  CoveringOptions o;
  o.strength = t;
  o.seed = seed;
  return o;
}

}  // namespace

TEST(Covering, StandardCasesReachTheBestKnownSizes) {
  EXPECT_EQ(covering(grid(std::vector<int>(5, 4)), strength(2)).size(), 16u);
  EXPECT_EQ(covering(grid(std::vector<int>(10, 2)), strength(2)).size(), 6u);
  EXPECT_EQ(covering(grid(std::vector<int>(5, 4)), strength(3)).size(), 64u);
  EXPECT_EQ(covering(grid(std::vector<int>(4, 3)), strength(2)).size(), 9u);
  for (auto [k, v, t] :
       {std::tuple{5, 4, 2}, std::tuple{10, 2, 2}, std::tuple{5, 4, 3}, std::tuple{4, 3, 2}})
    EXPECT_TRUE(covers(covering(grid(std::vector<int>(k, v)), strength(t)), t, false));
}

TEST(Covering, SearchedArraysCoverAndShrink) {
  Space s = grid({3, 3, 3, 3, 3, 3});  // CAN(2,6,3) = 12; IPOG alone gives more
  CoveringResult r = covering_report(s, strength(2, 1));
  EXPECT_TRUE(covers(r.design, 2, false));
  EXPECT_LE(r.design.size(), 13u);
  EXPECT_LE(r.design.size(), r.constructed);
  EXPECT_EQ(r.method, "IPOG + annealing");
  Space mixed = grid({5, 4, 3, 2, 2, 3, 4});
  for (int t = 1; t <= 3; ++t) EXPECT_TRUE(covers(covering(mixed, strength(t)), t, false)) << t;
}

TEST(Covering, StrengthFourOnASmallSpace) {
  Space s = grid({2, 3, 2, 2, 3, 2});
  Design d = covering(s, strength(4));
  EXPECT_TRUE(covers(d, 4, false));
  EXPECT_LT(d.size(), 144u);
}

TEST(Covering, SameSeedSameArray) {
  Space s = grid({3, 4, 3, 2, 5, 3, 3});
  Design a = covering(s, strength(2, 7)), b = covering(s, strength(2, 7));
  EXPECT_EQ(a.rows, b.rows);
}

TEST(Covering, ConstraintsAreHonouredAndImpossibleTuplesCounted) {
  Space s = two_stage();
  CoveringResult r = covering_report(s, strength(2));
  long required = 0;
  EXPECT_TRUE(covers(r.design, 2, true, &required));
  EXPECT_EQ(r.required, required);
  EXPECT_EQ(r.excluded, 4 + 3);  // (o1, o2) with o1 == o2 and (c1, c2) with c1 == c2
  EXPECT_NE(r.design.notes.back().find("7 of"), std::string::npos);
}

TEST(Covering, ImplicationsMakeSomeTuplesUnreachable) {
  Space s = grid({3, 3, 3});
  // f0 == f00 => f1 != f10, and f1 == f10 => f2 != f20: so (f0=0, f1=0) never occurs.
  s.constraints.push_back(
      implies(compare(factor_term(0), CmpOp::Eq, level_term("f00"), "f0 == f00"),
              compare(factor_term(1), CmpOp::Ne, level_term("f10"), "f1 != f10"), "c1"));
  CoveringResult r = covering_report(s, strength(2));
  EXPECT_TRUE(covers(r.design, 2, true));
  EXPECT_EQ(r.excluded, 1);
}

TEST(Covering, IncludeRowsComeFirstAndCount) {
  Space s = grid({3, 3, 3, 3});
  CoveringOptions o = strength(2);
  o.include = {{2, 2, 2, 2}, {0, 1, 2, 0}};
  Design d = covering(s, o);
  ASSERT_GE(d.size(), 9u);
  EXPECT_EQ(d.rows[0], (Tuple{2, 2, 2, 2}));
  EXPECT_EQ(d.rows[1], (Tuple{0, 1, 2, 0}));
  EXPECT_TRUE(covers(d, 2, false));
  CoveringOptions bad = strength(2);
  bad.include = {{1, 0, 1, 2}};
  try {
    covering(two_stage(), bad);
    FAIL();
  } catch (const DesignError& e) {
    EXPECT_STREQ(e.what(),
                 "covering: include row 0 (obj1, rec0, obj1, rec2) violates constraint 'o1 != o2'");
  }
}

TEST(Covering, BadOptionsAreErrors) {
  EXPECT_THROW(covering(grid({2, 2}), strength(3)), DesignError);
  EXPECT_THROW(covering(grid({2, 2, 2, 2, 2}), strength(5)), DesignError);
  EXPECT_THROW(covering(grid({2, 2}), strength(0)), DesignError);
  EXPECT_THROW(covering(grid(std::vector<int>(60, 7)), strength(4)),
               DesignError);  // 1.2e9 4-tuples
  Space impossible = grid({2, 2});
  impossible.constraints.push_back(
      compare(factor_term(0), CmpOp::Eq, level_term("nothing"), "f0 == nothing"));
  EXPECT_THROW(covering(impossible, strength(2)), DesignError);
}

TEST(Covering, TimeBoundStillGivesACompleteArray) {
  // IPOG takes microseconds here; with unbounded patience only the clock ends the improvement.
  Space s = grid(std::vector<int>(12, 3));
  CoveringOptions o = strength(2);
  o.time_limit = 0.2;
  o.patience = std::numeric_limits<long>::max();
  CoveringResult r = covering_report(s, o);
  EXPECT_TRUE(r.time_bound_hit);
  EXPECT_LE(r.design.size(), r.constructed);
  EXPECT_TRUE(covers(r.design, 2, false));
  EXPECT_NE(r.design.notes.back().find("time bound"), std::string::npos);
  o.time_limit = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(covering(s, o), DesignError);
}

// 16 factors of 8 levels at strength 4: 7.4 million 4-tuples, about 15 s of IPOG. The time limit
// ends the construction (an error: there is no array yet) well within a generous bound.
TEST(Covering, TimeLimitEndsALongConstruction) {
  CoveringOptions o = strength(4);
  o.time_limit = 0.3;
  auto start = std::chrono::steady_clock::now();
  try {
    covering(grid(std::vector<int>(16, 8)), o);
    FAIL() << "the construction should not finish in 0.3 s";
  } catch (const DesignError& e) {
    EXPECT_NE(std::string(e.what()).find("time_limit 0.3 s ran out"), std::string::npos)
        << e.what();
  }
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 30.0);
}

TEST(Covering, InterruptStopsTheSearchAndIsCleared) {
  std::atomic<bool> interrupt{true};
  CoveringOptions o = strength(4);
  o.time_limit = 600;
  o.interrupt = &interrupt;
  try {
    covering(grid(std::vector<int>(16, 8)), o);
    FAIL() << "an interrupt should stop the search";
  } catch (const DesignError& e) {
    EXPECT_STREQ(e.what(), "covering: interrupted");
  }
  EXPECT_FALSE(interrupt.load());
  o.strength = 2;
  EXPECT_TRUE(covers(covering(grid({3, 3, 3}), o), 2, false));  // cleared: the next search runs
}

TEST(Covering, BinaryPairsAreOptimalForEveryWidth) {
  // CAN(2, k, 2) is the least N with C(N-1, ceil(N/2)) >= k (Kleitman-Spencer, Katona).
  const std::vector<std::pair<int, size_t>> expected = {{4, 5},  {5, 6},  {10, 6}, {11, 7},
                                                        {15, 7}, {16, 8}, {35, 8}, {36, 9}};
  for (auto [k, n] : expected) {
    Design d = covering(grid(std::vector<int>(k, 2)), strength(2));
    EXPECT_EQ(d.size(), n) << k;
    EXPECT_TRUE(covers(d, 2, false)) << k;
  }
}
