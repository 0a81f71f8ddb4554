// The coverage model: features, the fit (recovers known weights within their standard errors,
// standard errors shrink as data grow, the spread between runs), the seen-pair prior and the
// model's checks.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "space_fixtures.hpp"
#include "tess/design/basic.hpp"
#include "tess/design/coverage_model.hpp"
#include "tess/design/orthogonal.hpp"
#include "tess/design/sample.hpp"

using namespace tess::design;
using namespace tess::design::testing;

namespace {

double sigmoid(double z) { return 1.0 / (1.0 + std::exp(-z)); }

// Synthetic results: random training sets of PPP of several sizes, every tuple evaluated
// `episodes` times with success drawn from the logistic model with weights `w`, each set's
// logits shifted by a draw of N(0, spread^2) (a run that learned better or worse).
std::vector<MeasuredSet> synthetic(const Space& s, const std::vector<double>& w, int sets,
                                   int episodes, uint64_t seed, double spread = 0) {
  Rng rng(seed);
  std::vector<MeasuredSet> out;
  Design all = full(s);
  for (int i = 0; i < sets; ++i) {
    size_t n = 4 + rng.below(13);
    MeasuredSet m;
    m.train = sample(s, n, SampleCover::None, rng.bits() >> 1).rows;
    CoverageCounts counts(s, m.train);
    const double shift = spread * rng.normal();
    for (const Tuple& t : all.rows) {
      TupleFeatures f = counts.features(t);
      double z = shift;
      for (size_t j = 0; j < w.size(); ++j) z += w[j] * f.x[j];
      int wins = 0;
      for (int e = 0; e < episodes; ++e) wins += rng.uniform() < sigmoid(z);
      m.tested.push_back({t, episodes, wins});
    }
    out.push_back(m);
  }
  return out;
}

// intercept, in_train, seen (obj, cont), seen (obj, button), seen (cont, button), repeats,
// level frequency, unseen levels
const std::vector<double> kTrue = {-3.0, 2.5, 1.5, 0.5, 1.0, 0.4, 0.3, -2.0};

}  // namespace

TEST(CoverageFeatures, CountsPairsAndLevels) {
  Space s = ppp();
  std::vector<Tuple> train = {{0, 0, 0}, {0, 0, 1}, {1, 1, 1}};
  CoverageCounts counts(s, train);
  TupleFeatures f = counts.features({0, 0, 2});  // (obj, cont) seen twice, the others never
  EXPECT_FALSE(f.in_train);
  EXPECT_EQ(f.seen, 1);
  ASSERT_EQ(f.x.size(), feature_count(3));
  EXPECT_EQ(f.x[2], 1);
  EXPECT_EQ(f.x[3], 0);
  EXPECT_EQ(f.x[4], 0);
  EXPECT_NEAR(f.x[5], std::log(2.0) / 3, 1e-12);
  EXPECT_NEAR(f.x[6], (std::log1p(2.0) + std::log1p(2.0) + std::log1p(0.0)) / 3, 1e-12);
  EXPECT_EQ(f.unseen_levels, 1);  // button 2: no training tuple holds it
  EXPECT_NEAR(f.x[7], 1.0 / 3, 1e-12);
  EXPECT_EQ(counts.features({1, 0, 1}).x[7], 0);
  EXPECT_TRUE(counts.features({1, 1, 1}).in_train);
  EXPECT_EQ(counts.features({1, 1, 1}).seen, 3);
  EXPECT_EQ(feature_names({"a", "b", "c"})[3], "seen (a, c)");
}

TEST(CoverageFit, RecoversKnownWeightsWithinTheirStandardErrors) {
  Space s = ppp();
  std::vector<MeasuredSet> sets = synthetic(s, kTrue, 60, 20, 7);
  FitOptions o;
  o.ridge = 0;
  CoverageModel m = fit(s, sets, o);
  ASSERT_EQ(m.weights.size(), kTrue.size());
  for (size_t i = 0; i < kTrue.size(); ++i) {
    EXPECT_GT(m.se(i), 0) << m.names[i];
    EXPECT_LT(std::fabs(m.weights[i] - kTrue[i]), 3.5 * m.se(i))
        << m.names[i] << ": fitted " << m.weights[i] << " +- " << m.se(i) << ", true " << kTrue[i];
  }
  EXPECT_EQ(m.sets, 60);
  EXPECT_EQ(m.tuples, 60 * 64);
  EXPECT_LT(m.log_likelihood, 0);
}

TEST(CoverageFit, StandardErrorsShrinkLikeOneOverRootN) {
  Space s = ppp();
  FitOptions o;
  o.ridge = 0;
  CoverageModel small = fit(s, synthetic(s, kTrue, 40, 10, 3), o);
  CoverageModel large = fit(s, synthetic(s, kTrue, 40, 40, 3), o);
  for (size_t i = 0; i < kTrue.size(); ++i) {
    double ratio = large.se(i) / small.se(i);
    EXPECT_GT(ratio, 0.35) << small.names[i];
    EXPECT_LT(ratio, 0.65) << small.names[i];
  }
}

TEST(CoverageFit, EstimatesTheSpreadBetweenRuns) {
  Space s = ppp();
  FitOptions o;
  o.ridge = 0;
  const CoverageModel none = fit(s, synthetic(s, kTrue, 60, 20, 5), o);
  EXPECT_LT(none.run_spread, 0.15);
  const CoverageModel some = fit(s, synthetic(s, kTrue, 60, 20, 5, 0.8), o);
  EXPECT_GT(some.run_spread, 0.55);
  EXPECT_LT(some.run_spread, 1.05);
  // One set: nothing to tell a run's shift from the intercept.
  EXPECT_EQ(fit(s, synthetic(s, kTrue, 1, 20, 5, 0.8), o).run_spread, 0);
  // The intervals widen with it: a new run's OOD mean lands in its interval about 95% of the
  // time, where the weights' uncertainty alone would miss most.
  Prediction with = predict(&some, s, orthogonal(s).rows);
  CoverageModel weights_only = some;
  weights_only.run_spread = 0;
  Prediction without = predict(&weights_only, s, orthogonal(s).rows);
  EXPECT_GT(with.ood_hi - with.ood_lo, 2 * (without.ood_hi - without.ood_lo));
  int inside = 0, runs = 200;
  Rng rng(9);
  CoverageCounts counts(s, orthogonal(s).rows);
  for (int r = 0; r < runs; ++r) {
    const double shift = 0.8 * rng.normal();
    double sum = 0;
    int n = 0;
    for (const Tuple& t : full(s).rows) {
      TupleFeatures f = counts.features(t);
      if (f.in_train) continue;
      double z = shift;
      for (size_t j = 0; j < kTrue.size(); ++j) z += kTrue[j] * f.x[j];
      sum += sigmoid(z), ++n;
    }
    inside += sum / n >= with.ood_lo && sum / n <= with.ood_hi;
  }
  EXPECT_GT(inside, 0.85 * runs);
}

TEST(CoverageFit, RidgeKeepsSeparatedDataFinite) {
  Space s = ppp();
  // Every training tuple succeeds and nothing else does: in_train separates perfectly.
  MeasuredSet m;
  m.train = diagonal(s).rows;
  for (const Tuple& t : full(s).rows)
    m.tested.push_back(
        {t, 5, m.train.end() != std::find(m.train.begin(), m.train.end(), t) ? 5 : 0});
  CoverageModel model = fit(s, {m});
  for (double w : model.weights) EXPECT_TRUE(std::isfinite(w));
  EXPECT_GT(model.weights[1], 3);  // in_train
  EXPECT_THROW(fit(s, {}), DesignError);
  FitOptions bad;
  bad.ridge = -1;
  EXPECT_THROW(fit(s, {m}, bad), DesignError);
}

TEST(CoveragePrior, IsTheSeenPairCurveOfQ1) {
  Space s = ppp();
  Prediction p = predict(nullptr, s, diagonal(s).rows);
  EXPECT_EQ(p.source, "seen-pair prior");
  ASSERT_EQ(p.tuples.size(), 64u);
  const double expected[] = {8.0 / 335, 119.0 / 820, 131.0 / 415, 46.0 / 90};
  for (const TuplePrediction& t : p.tuples) {
    if (t.in_train) {
      EXPECT_NEAR(t.p, 258.0 / 260, 1e-12);
    } else {
      EXPECT_NEAR(t.p, expected[t.seen], 1e-12) << t.seen;
      EXPECT_LE(t.lo, t.p);
      EXPECT_GE(t.hi, t.p);
    }
  }
  // The rounded numbers the docs quote.
  EXPECT_NEAR(100 * expected[0], 2.4, 0.05);
  EXPECT_NEAR(100 * expected[1], 14.5, 0.05);
  EXPECT_NEAR(100 * expected[2], 31.6, 0.05);
  EXPECT_NEAR(100 * expected[3], 51.1, 0.05);
  EXPECT_NEAR(p.id, 258.0 / 260, 1e-12);
  // Diagonal: 36 held-out tuples see one pair, 24 none.
  EXPECT_NEAR(p.ood, (36 * expected[1] + 24 * expected[0]) / 60, 1e-12);
}

TEST(CoveragePrior, ScalesToOtherPairCounts) {
  Space s = grid({2, 2, 2, 2});  // 6 pairs: 3 seen of 6 reads the curve at 1.5, 2 of 6 at 1
  std::vector<Tuple> train = {{0, 0, 0, 0}, {1, 1, 1, 1}};
  Prediction p = predict(nullptr, s, train);
  int checked = 0;
  for (const TuplePrediction& t : p.tuples) {
    if (t.in_train) continue;
    if (t.seen == 3) {
      EXPECT_NEAR(t.p, (119.0 / 820 + 131.0 / 415) / 2, 1e-12);
      ++checked;
    } else if (t.seen == 2) {
      EXPECT_NEAR(t.p, 119.0 / 820, 1e-12);
      ++checked;
    }
  }
  EXPECT_EQ(checked, 14);  // 8 tuples with three levels alike, 6 with two and two
}

TEST(CoveragePrior, AnUnseenLevelGetsTheFirstPoint) {
  Space s = ppp();
  std::vector<Tuple> train = {{0, 0, 0}, {0, 0, 1}, {1, 1, 1}};  // no milk, no plate
  Prediction p = predict(nullptr, s, train);
  for (const TuplePrediction& t : p.tuples)
    if (t.tuple == Tuple{3, 0, 0}) {
      EXPECT_NEAR(t.p, 8.0 / 335, 1e-12);  // (cont, button) seen, milk never
    }
}

TEST(CoveragePredict, FittedModelIntervalsAndFactorCheck) {
  Space s = ppp();
  FitOptions o;
  o.ridge = 0;
  CoverageModel m = fit(s, synthetic(s, kTrue, 30, 20, 11), o);
  Prediction p = predict(&m, s, orthogonal(s).rows);
  for (const TuplePrediction& t : p.tuples) {
    EXPECT_LT(t.lo, t.p);
    EXPECT_GT(t.hi, t.p);
  }
  EXPECT_LE(p.ood_lo, p.ood);
  EXPECT_GE(p.ood_hi, p.ood);
  Space other = two_stage();
  try {
    predict(&m, other, {});
    FAIL() << "expected an error";
  } catch (const DesignError& e) {
    EXPECT_NE(std::string(e.what()).find("fitted on factors (obj, cont, button)"),
              std::string::npos)
        << e.what();
  }
}

TEST(CoveragePredict, NamesFeaturesTheDataNeverHeld) {
  Space s = ppp();
  // Every fitted training set holds every level (the diagonal and one more tuple), so no fitted
  // tuple has an unseen level. The outcomes are synthetic's; only the features matter here.
  std::vector<MeasuredSet> sets = synthetic(s, kTrue, 20, 10, 13);
  for (size_t i = 0; i < sets.size(); ++i) {
    sets[i].train = diagonal(s).rows;
    sets[i].train.push_back(orthogonal(s).rows[i % 16]);
  }
  const CoverageModel m = fit(s, sets);
  const size_t unseen = feature_count(3) - 1;
  ASSERT_EQ(m.names[unseen], "unseen levels");
  ASSERT_EQ(m.observed.size(), m.names.size());
  for (size_t i = 0; i < m.names.size(); ++i) EXPECT_EQ(m.observed[i], i != unseen) << m.names[i];
  EXPECT_NE(summary(m).find("unseen levels          0.000"), std::string::npos) << summary(m);
  EXPECT_NE(summary(m).find("no data"), std::string::npos);
  // A training set holding every level predicts inside the data; one leaving a button out
  // does not, for exactly the held-out tuples with that button.
  const Prediction inside = predict(&m, s, {{0, 0, 0}, {1, 1, 1}, {2, 2, 2}, {3, 3, 3}});
  EXPECT_EQ(inside.extrapolated, 0);
  EXPECT_TRUE(inside.unobserved.empty());
  const Prediction outside = predict(&m, s, {{0, 0, 0}, {1, 1, 1}, {2, 2, 2}, {3, 3, 2}});
  EXPECT_EQ(outside.extrapolated, 16);  // every tuple with button 3
  EXPECT_EQ(outside.unobserved, std::vector<std::string>{"unseen levels"});
}
