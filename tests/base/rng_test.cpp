// The shared generator: same seed same stream, draws in range and evenly spread, and the
// streams of the three generators it replaced (simulator, designs, policy), pinned.
#include "tess/base/rng.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <stdexcept>
#include <vector>

namespace tess::base {
namespace {

TEST(Rng, SameSeedSameStream) {
  Rng a(42), b(42), c(43);
  EXPECT_NE(a.bits(), c.bits());
  b.bits();
  for (int i = 0; i < 100; ++i) EXPECT_EQ(a.bits(), b.bits());
  // mt19937_64's 10000th output for the default seed is fixed by the C++ standard.
  Rng d(5489);
  for (int i = 0; i < 9999; ++i) d.bits();
  EXPECT_EQ(d.bits(), 9981545732273789042ull);
}

TEST(Rng, DrawsStayInRangeAndSpreadEvenly) {
  Rng r(7);
  int counts[5] = {};
  double lo = 1, hi = 0;
  for (int i = 0; i < 50000; ++i) {
    const double u = r.uniform();
    lo = std::min(lo, u), hi = std::max(hi, u);
    const std::size_t k = r.below(5);
    ASSERT_LT(k, 5u);
    ++counts[k];
  }
  EXPECT_GE(lo, 0.0);
  EXPECT_LT(hi, 1.0);
  for (int c : counts) EXPECT_NEAR(c, 10000, 400);
  const double x = r.uniform(-2, 3);
  EXPECT_GE(x, -2);
  EXPECT_LT(x, 3);
}

TEST(Rng, PermutationsArePermutationsAndVary) {
  Rng r(9);
  const std::vector<int> p = r.permutation(6), q = r.permutation(6);
  std::vector<int> sorted = p;
  std::sort(sorted.begin(), sorted.end());
  std::vector<int> iota(6);
  std::iota(iota.begin(), iota.end(), 0);
  EXPECT_EQ(sorted, iota);
  EXPECT_NE(p, q);
}

// Values drawn by the old sim::Rng::index, design::Rng::below / shuffle and nn::Rng (seed 42).
TEST(Rng, KeepsTheStreamsOfTheGeneratorsItReplaced) {
  Rng a(42);
  EXPECT_EQ(a.below(1000), 406u);
  EXPECT_EQ(a.below(1000), 824u);
  EXPECT_EQ(a.below(1000), 450u);
  EXPECT_EQ(a.permutation(6), (std::vector<int>{2, 3, 4, 5, 1, 0}));
  EXPECT_EQ(a.below(1), 0u);  // no draw
  EXPECT_EQ(a.bits(), 5052085463162682550ull);

  Rng n(42);
  EXPECT_EQ(n.below_modulo(1000), 406u);
  EXPECT_EQ(n.below_modulo(1000), 824u);
  EXPECT_EQ(n.below_modulo(1000), 450u);
  EXPECT_EQ(n.normal(), 1.6390009625516795);
  EXPECT_EQ(n.normal(), -1.1401186747857304);
  EXPECT_EQ(n.split().uniform(), 0.91861087546770126);
}

TEST(Rng, ModuloDrawsAlwaysTakeOneDraw) {
  Rng a(3), b(3);
  EXPECT_EQ(a.below_modulo(1), 0u);
  b.bits();
  EXPECT_EQ(a.bits(), b.bits());
}

TEST(Rng, StateRoundTripsMidNormalPair) {
  Rng a(5);
  a.normal();  // leaves the second value of the pair cached
  Rng b(0);
  b.set_state(a.state());
  for (int i = 0; i < 5; ++i) EXPECT_EQ(a.normal(), b.normal());
  EXPECT_THROW(b.set_state("not a state"), std::invalid_argument);
}

}  // namespace
}  // namespace tess::base
