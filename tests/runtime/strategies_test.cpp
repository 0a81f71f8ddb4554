// Gao et al.'s strategies: the L varies one factor at a time from its base, the stair changes
// one factor per step and collects every level; both respect the constraints.
#include <gtest/gtest.h>

#include <set>

#include "space_fixtures.hpp"
#include "tess/design/strategies.hpp"

using namespace tess::design;
using namespace tess::design::testing;

namespace {

int differences(const Tuple& a, const Tuple& b) {
  int n = 0;
  for (size_t f = 0; f < a.size(); ++f) n += a[f] != b[f];
  return n;
}

bool every_level(const Design& d) {
  for (size_t f = 0; f < d.space->factors.size(); ++f) {
    std::set<int> have;
    for (const Tuple& t : d.rows) have.insert(t[f]);
    if (have.size() != d.space->factors[f].levels.size()) return false;
  }
  return true;
}

}  // namespace

TEST(LShape, VariesOneFactorAtATimeFromTheBase) {
  Space s = ppp();
  Design d = l_shape(s);
  ASSERT_EQ(d.size(), 10u);  // 1 + 3 x 3
  EXPECT_EQ(d.rows[0], (Tuple{0, 0, 0}));
  for (size_t i = 1; i < d.size(); ++i) EXPECT_EQ(differences(d.rows[0], d.rows[i]), 1);
  EXPECT_TRUE(every_level(d));
  Design based = l_shape(s, Tuple{2, 1, 3});
  EXPECT_EQ(based.rows[0], (Tuple{2, 1, 3}));
  EXPECT_EQ(based.size(), 10u);
}

TEST(LShape, LeavesOutInvalidTuples) {
  Space s = two_stage(3, 3);
  Design d = l_shape(s);
  for (const Tuple& t : d.rows) EXPECT_TRUE(s.valid(t));
  EXPECT_FALSE(d.notes.empty());
  EXPECT_THROW(l_shape(s, Tuple{0, 0, 0, 0}), DesignError);  // an invalid base
}

TEST(Stair, ChangesOneFactorPerStepAndCoversEveryLevel) {
  Space s = ppp();
  Design d = stair(s);
  ASSERT_EQ(d.size(), 10u);
  for (size_t i = 1; i < d.size(); ++i) EXPECT_EQ(differences(d.rows[i - 1], d.rows[i]), 1);
  EXPECT_EQ(d.rows[1], (Tuple{1, 0, 0}));
  EXPECT_EQ(d.rows[2], (Tuple{1, 1, 0}));
  EXPECT_EQ(d.rows[3], (Tuple{1, 1, 1}));
  EXPECT_TRUE(every_level(d));
  Design longer = stair(s, 16);
  ASSERT_EQ(longer.size(), 16u);
  EXPECT_EQ(std::vector<Tuple>(longer.rows.begin(), longer.rows.begin() + 10), d.rows);
  EXPECT_EQ(stair(s, 4).size(), 4u);
  EXPECT_THROW(stair(s, 65), DesignError);
}

TEST(Stair, RespectsConstraintsAndMixedLevels) {
  Space s = two_stage(4, 3);
  Design d = stair(s);
  std::set<Tuple> distinct(d.rows.begin(), d.rows.end());
  EXPECT_EQ(distinct.size(), d.size());
  for (const Tuple& t : d.rows) EXPECT_TRUE(s.valid(t));
  EXPECT_TRUE(every_level(d));
  Design mixed = stair(grid({2, 4, 3}));
  EXPECT_TRUE(every_level(mixed));
}
