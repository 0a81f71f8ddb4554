// Same seed, same bits: the seeded designs hash to pinned values (the actual hash is printed on
// a mismatch, as Box2D's determinism test does).
#include <gtest/gtest.h>

#include <cstdint>

#include "space_fixtures.hpp"
#include "tess/design/covering.hpp"
#include "tess/design/sample.hpp"

using namespace tess::design;
using namespace tess::design::testing;

namespace {

uint64_t fnv1a(const Design& d) {
  uint64_t h = 1469598103934665603ull;
  for (const Tuple& t : d.rows)
    for (int v : t) {
      h ^= static_cast<uint64_t>(v + 1);
      h *= 1099511628211ull;
    }
  return h;
}

void expect_hash(const Design& d, uint64_t expected, const char* what) {
  uint64_t actual = fnv1a(d);
  EXPECT_EQ(actual, expected) << what << ": actual hash 0x" << std::hex << actual;
}

}  // namespace

TEST(DesignDeterminism, SeededDesignsArePinned) {
  CoveringOptions o;
  o.strength = 2;
  o.seed = 11;
  o.patience = 50000;  // a move budget, so the wall-clock bound never decides the result
  o.time_limit = 60;
  Design c = covering(grid({3, 4, 3, 2, 5, 3, 3, 4}), o);
  Design constrained = covering(two_stage(), o);
  Design s = sample(ppp(), 8, SampleCover::Marginals, 5);
  Design p = cover_pairs(two_stage(), {"o1", "c2"}, 6, 12, 3);
  expect_hash(c, 0x87a8a811fe9c1610ull, "covering");
  expect_hash(constrained, 0x15cf8ddb9fd3f9dfull, "covering with constraints");
  expect_hash(s, 0xdf7f3e5207be495full, "sample");
  expect_hash(p, 0x400a03951ebc9c7bull, "cover_pairs");
}
