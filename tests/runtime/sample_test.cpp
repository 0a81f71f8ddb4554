// sample() and cover_pairs(): sizes, marginal coverage, the CovK sets, determinism and errors.
#include <gtest/gtest.h>

#include <set>

#include "design_checker.hpp"
#include "space_fixtures.hpp"
#include "tess/design/basic.hpp"
#include "tess/design/sample.hpp"

using namespace tess::design;
using namespace tess::design::testing;

namespace {

bool every_level_appears(const Design& d) {
  for (size_t f = 0; f < d.space->factors.size(); ++f) {
    std::set<int> have;
    for (const Tuple& t : d.rows) have.insert(t[f]);
    if (have.size() != d.space->factors[f].levels.size()) return false;
  }
  return true;
}

// The 36-task space of Q3: o1 in 4 objects, o2 another of them, c2 in 3 receptacles.
Space q3_space() {
  Space s;
  s.name = "Q3";
  s.factors = {make_factor("o1", 4, "obj"), make_factor("o2", 4, "obj"),
               make_factor("c2", 3, "rec")};
  s.constraints = {differ(s, 0, 1)};
  return s;
}

}  // namespace

TEST(Sample, MarginalsCoverEveryLevel) {
  Space s = ppp();
  for (size_t n : {4, 5, 8, 12}) {
    for (uint64_t seed = 0; seed < 5; ++seed) {
      Design d = sample(s, n, SampleCover::Marginals, seed);
      EXPECT_EQ(d.size(), n);
      EXPECT_TRUE(rows_ok(d));
      EXPECT_TRUE(every_level_appears(d)) << n << " " << seed;
    }
  }
  EXPECT_EQ(sample(s, 8, SampleCover::Marginals, 3).rows,
            sample(s, 8, SampleCover::Marginals, 3).rows);
  EXPECT_NE(sample(s, 8, SampleCover::Marginals, 3).rows,
            sample(s, 8, SampleCover::Marginals, 4).rows);
}

TEST(Sample, PlainAndErrors) {
  Design d = sample(two_stage(), 10, SampleCover::None, 1);
  EXPECT_EQ(d.size(), 10u);
  EXPECT_TRUE(rows_ok(d));
  EXPECT_THROW(sample(ppp(), 65, SampleCover::None, 0), DesignError);
  try {
    sample(ppp(), 3, SampleCover::Marginals, 0);
    FAIL();
  } catch (const DesignError& e) {
    EXPECT_STREQ(e.what(),
                 "sample: 3 tuples cannot cover the 4 levels of factor 'obj'; ask for at least 4 "
                 "or use cover: \"none\"");
  }
  EXPECT_EQ(parse_sample_cover("none"), SampleCover::None);
  try {
    sample(grid({2, 0}), 1, SampleCover::None, 0);
    FAIL();
  } catch (const DesignError& e) {
    EXPECT_STREQ(e.what(), "factor 'f1' of space 'G' has no levels");
  }
  EXPECT_THROW(parse_sample_cover("pairs"), DesignError);
}

TEST(CoverPairs, BuildsThePapersCovSets) {
  Space s = q3_space();
  for (size_t k : {4, 6, 9, 12}) {
    Design d = cover_pairs(s, {"o1", "c2"}, k, 12, 0);
    ASSERT_EQ(d.size(), 12u);
    EXPECT_TRUE(rows_ok(d));
    std::set<std::pair<int, int>> pairs;
    std::map<std::pair<int, int>, int> uses;
    for (const Tuple& t : d.rows) pairs.insert({t[0], t[2]}), ++uses[{t[0], t[2]}];
    EXPECT_EQ(pairs.size(), k);
    EXPECT_TRUE(every_level_appears(d)) << "Cov" << k;
    if (12 % k == 0) {
      for (const auto& [pair, n] : uses) EXPECT_EQ(n, static_cast<int>(12 / k));
    }
    // o2 is balanced: each object 3 times.
    std::map<int, int> o2;
    for (const Tuple& t : d.rows) ++o2[t[1]];
    for (const auto& [level, n] : o2) EXPECT_EQ(n, 3) << "Cov" << k;
  }
  EXPECT_EQ(cover_pairs(s, {"o1", "c2"}, 6, 12, 9).rows,
            cover_pairs(s, {"o1", "c2"}, 6, 12, 9).rows);
}

TEST(CoverPairs, Errors) {
  Space s = q3_space();
  EXPECT_THROW(cover_pairs(s, {"o1"}, 4, 12), DesignError);
  EXPECT_THROW(cover_pairs(s, {"o1", "o1"}, 4, 12), DesignError);
  EXPECT_THROW(cover_pairs(s, {"o1", "c2"}, 13, 20), DesignError);
  EXPECT_THROW(cover_pairs(s, {"o1", "c2"}, 6, 5), DesignError);
  EXPECT_THROW(cover_pairs(s, {"o1", "c2"}, 4, 13), DesignError);  // 4 pairs x 3 tuples each = 12
  try {
    cover_pairs(s, {"o1", "c3"}, 4, 12);
    FAIL();
  } catch (const DesignError& e) {
    EXPECT_STREQ(e.what(), "cover_pairs: unknown factor 'c3' (did you mean 'c2'?)");
  }
}
