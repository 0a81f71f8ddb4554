// Orthogonal arrays: exact balance where the construction promises it, notes where collapsing
// loses it, and errors that point to covering.
#include <gtest/gtest.h>

#include "design_checker.hpp"
#include "space_fixtures.hpp"
#include "tess/design/orthogonal.hpp"

using namespace tess::design;
using namespace tess::design::testing;

TEST(Orthogonal, PickPlacePressGivesSixteenBalancedTuples) {
  Design d = orthogonal(ppp(), 2);
  ASSERT_EQ(d.size(), 16u);
  EXPECT_TRUE(orthogonal_ok(d, 2, true));
  EXPECT_TRUE(d.notes.empty());
  // GF(4) addition is XOR: the paper's set, button = object XOR container.
  for (const Tuple& t : d.rows) EXPECT_EQ(t[2], t[0] ^ t[1]);
}

class UniformOA : public ::testing::TestWithParam<std::tuple<int, int, int>> {};

TEST_P(UniformOA, IsExactlyBalanced) {
  auto [q, k, t] = GetParam();
  Design d = orthogonal(grid(std::vector<int>(k, q)), t);
  EXPECT_TRUE(orthogonal_ok(d, t, true)) << "q " << q << " k " << k << " t " << t;
  if (t == 2 && k <= q + 1) {
    EXPECT_EQ(d.size(), static_cast<size_t>(q * q));
  }
}

INSTANTIATE_TEST_SUITE_P(
    Constructions, UniformOA,
    ::testing::Values(std::tuple{2, 3, 2}, std::tuple{3, 4, 2}, std::tuple{4, 5, 2},
                      std::tuple{5, 6, 2}, std::tuple{7, 8, 2}, std::tuple{8, 9, 2},
                      std::tuple{9, 10, 2}, std::tuple{3, 13, 2}, std::tuple{2, 7, 2},
                      std::tuple{4, 6, 3}, std::tuple{5, 6, 3}, std::tuple{8, 10, 3},
                      std::tuple{8, 6, 4}, std::tuple{3, 4, 3}, std::tuple{6, 3, 2},
                      std::tuple{2, 4, 3}, std::tuple{5, 3, 1}));

TEST(Orthogonal, MixedLevelsCollapseWithANote) {
  Design d = orthogonal(grid({3, 4, 4}), 2);
  EXPECT_EQ(d.size(), 16u);
  EXPECT_TRUE(orthogonal_ok(d, 2, false));
  ASSERT_EQ(d.notes.size(), 2u);
  EXPECT_NE(d.notes[1].find("exact balance lost"), std::string::npos);
  // 2 divides 4: collapsing keeps exact balance, and the note says only that levels collapsed.
  Design even = orthogonal(grid({2, 4, 4}), 2);
  EXPECT_TRUE(orthogonal_ok(even, 2, true));
  EXPECT_EQ(even.notes.size(), 1u);
}

TEST(Orthogonal, NoArrayErrorSuggestsCovering) {
  try {
    orthogonal(grid(std::vector<int>(7, 4)), 3);
    FAIL();
  } catch (const DesignError& e) {
    EXPECT_STREQ(e.what(),
                 "no orthogonal array of strength 3 for levels 4 x 4 x 4 x 4 x 4 x 4 x 4: Bush's "
                 "construction over "
                 "GF(4) gives at most 6 factors; use covering(S, strength: 3)");
  }
  EXPECT_THROW(orthogonal(grid({2, 2, 2, 2, 2}), 3), DesignError);
  EXPECT_THROW(orthogonal(grid({3, 3}), 3), DesignError);
}

TEST(Orthogonal, ConstraintsThatAnArrayCannotHonourAreAnError) {
  try {
    orthogonal(two_stage(), 2);
    FAIL();
  } catch (const DesignError& e) {
    std::string m = e.what();
    EXPECT_NE(m.find("violates constraint 'o1 != o2'"), std::string::npos) << m;
    EXPECT_NE(m.find("use covering(S, strength: 2)"), std::string::npos) << m;
  }
}

TEST(Orthogonal, RawConstructionsHaveTheirShapes) {
  EXPECT_EQ(rao_hamming(3, 3).size(), 27u);
  EXPECT_EQ(rao_hamming(3, 3)[0].size(), 13u);
  EXPECT_EQ(bush(4, 3).size(), 64u);
  EXPECT_EQ(bush(4, 3)[0].size(), 6u);  // hyperoval: q + 2 columns for even q
  EXPECT_EQ(bush(5, 3)[0].size(), 6u);
  EXPECT_EQ(zero_sum(6, 2).size(), 36u);
}
