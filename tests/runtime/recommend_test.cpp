// recommend(): valid tuples only, never a given one, better than random draws on predicted OOD
// success, the same set for the same seed, and clear errors.
#include <gtest/gtest.h>

#include <set>

#include "space_fixtures.hpp"
#include "tess/design/basic.hpp"
#include "tess/design/coverage_model.hpp"
#include "tess/design/recommend.hpp"
#include "tess/design/sample.hpp"

using namespace tess::design;
using namespace tess::design::testing;

namespace {

RecommendOptions options(size_t budget, uint64_t seed = 0) {
  RecommendOptions o;
  o.budget = budget;
  o.seed = seed;
  return o;
}

}  // namespace

TEST(Recommend, ReturnsValidDistinctTuplesUnderConstraints) {
  Space s = two_stage(4, 4);  // o1 != o2, c1 != c2
  for (size_t b : {4, 8, 12}) {
    Recommendation r = recommend(s, options(b));
    ASSERT_EQ(r.design.size(), b);
    std::set<Tuple> seen;
    for (const Tuple& t : r.design.rows) {
      EXPECT_TRUE(s.valid(t)) << s.tuple_text(t);
      EXPECT_TRUE(seen.insert(t).second);
    }
  }
  Rng rng(5);
  for (int i = 0; i < 5; ++i) {
    Space random = random_space(rng, 4, 3);
    size_t valid = full(random).size();
    if (valid < 3) continue;
    for (const Tuple& t : recommend(random, options(3, i)).design.rows)
      EXPECT_TRUE(random.valid(t));
  }
}

TEST(Recommend, NeverReturnsAGivenTuple) {
  Space s = ppp();
  RecommendOptions o = options(6, 2);
  o.given = diagonal(s).rows;
  Recommendation r = recommend(s, o);
  ASSERT_EQ(r.design.size(), 6u);
  for (const Tuple& t : r.design.rows) EXPECT_FALSE(diagonal(s).contains(t)) << s.tuple_text(t);
  EXPECT_GT(r.predicted_ood, r.given_ood);
}

TEST(Recommend, BeatsRandomDrawsOnPredictedOodSuccess) {
  Space s = ppp();
  for (size_t b : {6, 8, 12}) {
    Recommendation r = recommend(s, options(b));
    double ours = predict(nullptr, s, r.design.rows).ood;
    EXPECT_NEAR(ours, r.predicted_ood, 1e-12);
    for (uint64_t seed = 1; seed <= 5; ++seed) {
      double drawn = predict(nullptr, s, sample(s, b, SampleCover::Marginals, seed).rows).ood;
      EXPECT_GT(ours, drawn) << "B = " << b << ", draw " << seed;
    }
  }
}

TEST(Recommend, IsDeterministicForASeed) {
  Space s = two_stage(4, 3);
  EXPECT_EQ(recommend(s, options(8, 4)).design.rows, recommend(s, options(8, 4)).design.rows);
}

TEST(Recommend, FollowsAFittedModelsPairWeights) {
  // A model in which only (o1, c2) matters: the recommended set covers as many (o1, c2) pairs
  // as it can, one per tuple.
  Space s = two_stage(4, 4);
  CoverageModel m;
  for (const Factor& f : s.factors) m.factors.push_back(f.name);
  m.names = feature_names(m.factors);
  m.weights.assign(m.names.size(), 0.0);
  m.weights[0] = -3;
  for (size_t i = 0; i < m.names.size(); ++i)
    if (m.names[i] == "seen (o1, c2)") m.weights[i] = 4;
  m.covariance.assign(m.names.size() * m.names.size(), 0.0);
  RecommendOptions o = options(8);
  o.model = &m;
  std::set<std::pair<int, int>> pairs;
  for (const Tuple& t : recommend(s, o).design.rows) pairs.insert({t[0], t[3]});
  EXPECT_EQ(pairs.size(), 8u);
}

TEST(Recommend, ErrorsNameTheProblem) {
  Space s = ppp();
  try {
    recommend(s, options(65));
    FAIL();
  } catch (const DesignError& e) {
    EXPECT_STREQ(e.what(),
                 "recommend: budget 65 is more than the 64 valid tuples; ask for at most 64");
  }
  RecommendOptions o = options(61);
  o.given = diagonal(s).rows;
  EXPECT_THROW(recommend(s, o), DesignError);
  o.budget = 60;
  EXPECT_EQ(recommend(s, o).design.size(), 60u);
  CoverageModel m;
  m.factors = {"o1", "c2"};
  o.model = &m;
  EXPECT_THROW(recommend(s, o), DesignError);
}
