// SplitMix64 and the seed derivations written on it keep the values they had when each was
// written out by hand.
#include "tess/base/seed.hpp"

#include <gtest/gtest.h>

namespace tess::base {
namespace {

TEST(Splitmix64, MatchesTheReferenceGenerator) {
  // The first outputs of SplitMix64 seeded with 0, as in Vigna's splitmix64.c.
  EXPECT_EQ(splitmix64(0), 0xE220A8397B1DCDAFull);
  EXPECT_EQ(splitmix64(kGoldenGamma), 0x6E789E6AA1B965F4ull);
  static_assert(splitmix64(0) == 0xE220A8397B1DCDAFull);
}

TEST(Splitmix64, TheKthOutputOfAGeneratorIsOneStep) {
  // The planner's attempt seeds were finaliser(seed + attempt * gamma).
  const std::uint64_t seed = 7;
  EXPECT_EQ(splitmix64(seed + kGoldenGamma * 2), 16616101746815609346ull);
  EXPECT_EQ(splitmix64(seed), 7191089600892374487ull);
}

TEST(Splitmix64, TheDerivationsWrittenOnItKeepTheirValues) {
  // experiment::episode_seed(7, 2, 5) and runtime::derive_seed(7, {2, 5}) as first written.
  EXPECT_EQ(splitmix64(splitmix64(splitmix64(7) ^ 2) ^ 5), 8699863324141622855ull);
  EXPECT_EQ(splitmix64(splitmix64(splitmix64(7) ^ splitmix64(3)) ^ splitmix64(6)),
            6939948048469363987ull);
}

}  // namespace
}  // namespace tess::base
