// The coverage model: a tuple's success probability as a logistic function of what the
// training set shows of it (whole tuple, pairs, pair repeats, level counts, unseen levels),
// fitted by maximum likelihood to measured results; and the default prior used before any fit.
#pragma once

#include <string>
#include <vector>

#include "tess/design/design.hpp"

namespace tess::design {

// What a training set shows of one tuple. Features, in ModelFeatures order:
//   0 intercept           1
//   1 in_train            the whole tuple is a training tuple
//   2.. seen (f, g)       one per factor pair, lexicographic: the pair of levels is in training
//   P+2 pair repeats      mean over pairs of log(count) for seen pairs (0 when each is seen once)
//   P+3 level frequency   mean over factors of log(1 + training tuples holding that level)
//   P+4 unseen levels     fraction of factors whose level no training tuple holds (a level the
//                         policy never saw: its log count alone cannot say how much that costs)
struct TupleFeatures {
  bool in_train = false;
  int seen = 0;           // seen pairs: the paper's seen-pair count
  int unseen_levels = 0;  // factors whose level no training tuple holds
  std::vector<double> x;  // the feature vector, size feature_count(k)
};

size_t feature_count(size_t factors);
// "intercept", "in_train", "seen (obj, cont)", ..., "pair repeats", "level frequency",
// "unseen levels".
std::vector<std::string> feature_names(const std::vector<std::string>& factors);

// The features from a tuple's counts: how many training tuples hold each of its pairs
// (lexicographic pairs) and each of its levels.
TupleFeatures make_features(const std::vector<int>& pair_counts,
                            const std::vector<int>& level_counts, bool in_train);
// The same into `out`, reusing its storage (for searches that evaluate many tuples).
void make_features(const std::vector<int>& pair_counts, const std::vector<int>& level_counts,
                   bool in_train, TupleFeatures& out);

// Pair and level counts of a training set, from which each tuple's features follow.
class CoverageCounts {
 public:
  CoverageCounts(const Space& s, const std::vector<Tuple>& train);
  TupleFeatures features(const Tuple& t) const;

 private:
  std::vector<int> sizes_;
  std::vector<std::pair<int, int>> pairs_;
  std::vector<std::vector<int>> pair_count_;   // [pair][level_f * n_g + level_g]
  std::vector<std::vector<int>> level_count_;  // [factor][level]
  std::vector<Tuple> train_sorted_;
};

// One measured training set: its tuples and, for each evaluated tuple, episodes and successes.
struct MeasuredTuple {
  Tuple tuple;
  int episodes = 0, successes = 0;
};
struct MeasuredSet {
  std::string label;
  std::vector<Tuple> train;
  std::vector<MeasuredTuple> tested;
};

struct CoverageModel {
  std::vector<std::string> factors;  // the factor names it was fitted on, in order
  std::vector<std::string> names;    // feature names
  std::vector<double> weights;       // one per feature (logit scale)
  // Whether some fitted tuple held the feature (non-zero). A weight of a feature the data never
  // held is the ridge's 0, not a measurement: predictions that lean on it are extrapolations.
  std::vector<bool> observed;
  std::vector<double>
      covariance;    // row-major, features x features: inverse penalised Fisher information
  double ridge = 0;  // Gaussian prior precision on every weight but the intercept
  // The spread between training runs: the standard deviation of a whole set's shift on the
  // logit scale (its policy succeeds more or less often everywhere than the weights say).
  double run_spread = 0;
  int sets = 0, tuples = 0;
  long episodes = 0, successes = 0;
  double log_likelihood = 0;  // at the fitted weights, without the penalty
  int iterations = 0;

  double se(size_t i) const;
  // The names of the features the data never held but `f` does (empty: f is inside the data).
  std::vector<std::string> unobserved_in(const TupleFeatures& f) const;
};

struct FitOptions {
  double ridge = 0.1;  // keeps weights finite when a feature separates successes from failures
  int max_iterations = 100;
};

// Newton's method (IRLS) on the binomial log-likelihood minus ridge/2 |w|^2 (intercept free).
// Then run_spread, as a random intercept per set u ~ N(0, tau^2) estimated by the method of
// moments from the sets' summed residuals (0 with fewer than 2 sets). Throws DesignError when
// there is nothing to fit or the iteration does not converge.
CoverageModel fit(const Space& s, const std::vector<MeasuredSet>& sets,
                  const FitOptions& options = {});

// The short printed summary: data, then a row per feature with weight, standard error and z
// (and "no data" for a feature the data never held).
std::string summary(const CoverageModel& m);

// A prediction for one tuple: probability and a 95% interval (fractions in [0, 1]). A fitted
// model's intervals hold the uncertainty of its weights and the spread between training runs,
// so they are where a new run of the set is expected to land.
struct TuplePrediction {
  Tuple tuple;
  bool in_train = false;
  int seen = 0;
  double p = 0, lo = 0, hi = 0;
};

struct Prediction {
  std::vector<TuplePrediction> tuples;  // every valid tuple of the space, first factor slowest
  double id = 0, ood = 0;               // mean predicted success over ID / OOD tuples (NaN: none)
  double ood_lo = 0, ood_hi = 0;        // a 95% interval of the OOD mean
  // OOD tuples whose features the fitted model's data never held, and those features' names.
  int extrapolated = 0;
  std::vector<std::string> unobserved;
  std::string source;  // "fitted model" or "seen-pair prior"
};

// The default prior: the seen-pair curve of the committed Q1 small-scale results (pooled
// held-out tuples of the six random sets, docs/results/q1_small/per_tuple.csv), indexed by the
// fraction of a tuple's pairs that training holds, scaled to 3 pairs and interpolated linearly.
// Those sets covered every level; a held-out tuple with a level training never shows gets the
// curve's first point (no seen pair), since nothing taught the policy that level.
struct PriorPoint {
  int seen;  // of 3 pairs
  int tuples, episodes, successes;
};
const std::vector<PriorPoint>& seen_pair_prior();
// In-distribution tuples of the same sets: the prior for a training tuple.
PriorPoint seen_pair_prior_id();

// Every valid tuple of `s` predicted against `train`; `model` null uses the prior. Throws when
// the model was fitted on other factors.
Prediction predict(const CoverageModel* model, const Space& s, const std::vector<Tuple>& train);

// One tuple's prediction from its features (the building block of predict and recommend).
TuplePrediction predict_tuple(const CoverageModel* model, size_t pair_count,
                              const TupleFeatures& f);

// The probability alone (no interval): what a search evaluates many times.
double predict_p(const CoverageModel* model, size_t pair_count, const TupleFeatures& f);

// Throws DesignError unless the model's factors are the space's factors, in order.
void check_model_space(const CoverageModel& m, const Space& s, const std::string& what);

}  // namespace tess::design
