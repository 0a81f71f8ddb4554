// predict(): every valid tuple's success from its coverage features, by the fitted model (with
// a delta-method interval) or by the seen-pair prior (with the prior's binomial intervals).
#include <algorithm>
#include <cmath>
#include <limits>

#include "tess/design/basic.hpp"
#include "tess/design/coverage_model.hpp"

namespace tess::design {

namespace {

constexpr double kZ95 = 1.959963984540054;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double sigmoid(double z) {
  return z >= 0 ? 1.0 / (1.0 + std::exp(-z)) : std::exp(z) / (1.0 + std::exp(z));
}

// Wilson's 95% score interval of a binomial proportion.
std::pair<double, double> wilson(int successes, int n) {
  double p = static_cast<double>(successes) / n, z2 = kZ95 * kZ95;
  double centre = (p + z2 / (2 * n)) / (1 + z2 / n);
  double half = kZ95 * std::sqrt(p * (1 - p) / n + z2 / (4.0 * n * n)) / (1 + z2 / n);
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

struct PriorValue {
  double p, lo, hi;
};

PriorValue prior_at(const PriorPoint& q) {
  auto [lo, hi] = wilson(q.successes, q.episodes);
  return {static_cast<double>(q.successes) / q.episodes, lo, hi};
}

// The curve read at `seen` of `pairs` pairs, scaled to the curve's 3 pairs; a tuple with an
// unseen level reads the first point.
PriorValue prior_curve(const TupleFeatures& f, size_t pairs) {
  const std::vector<PriorPoint>& curve = seen_pair_prior();
  if (f.in_train) return prior_at(seen_pair_prior_id());
  double at = pairs && !f.unseen_levels ? 3.0 * f.seen / static_cast<double>(pairs) : 0.0;
  size_t i = std::min<size_t>(static_cast<size_t>(at), curve.size() - 2);
  double frac = at - static_cast<double>(i);
  PriorValue a = prior_at(curve[i]), b = prior_at(curve[i + 1]);
  return {a.p + frac * (b.p - a.p), a.lo + frac * (b.lo - a.lo), a.hi + frac * (b.hi - a.hi)};
}

// prior_curve(f, pairs).p without the intervals, for searches.
double prior_p(const TupleFeatures& f, size_t pairs) {
  const std::vector<PriorPoint>& curve = seen_pair_prior();
  if (f.in_train) {
    const PriorPoint q = seen_pair_prior_id();
    return static_cast<double>(q.successes) / q.episodes;
  }
  double at = pairs && !f.unseen_levels ? 3.0 * f.seen / static_cast<double>(pairs) : 0.0;
  size_t i = std::min<size_t>(static_cast<size_t>(at), curve.size() - 2);
  double frac = at - static_cast<double>(i);
  double a = static_cast<double>(curve[i].successes) / curve[i].episodes;
  double b = static_cast<double>(curve[i + 1].successes) / curve[i + 1].episodes;
  return a + frac * (b - a);
}

}  // namespace

// Pooled from docs/results/q1_small/per_tuple.csv: the held-out tuples of the six random sets
// (random 6, 8 and 12, two draws each), 5 episodes a tuple, by seen pairs of (obj, cont),
// (obj, button), (cont, button).
const std::vector<PriorPoint>& seen_pair_prior() {
  static const std::vector<PriorPoint> curve = {
      {0, 67, 335, 8}, {1, 164, 820, 119}, {2, 83, 415, 131}, {3, 18, 90, 46}};
  return curve;
}

// The 52 training tuples of the same six sets: 258 of 260 episodes succeeded.
PriorPoint seen_pair_prior_id() { return {3, 52, 260, 258}; }

void check_model_space(const CoverageModel& m, const Space& s, const std::string& what) {
  bool same = m.factors.size() == s.factors.size();
  for (size_t f = 0; same && f < m.factors.size(); ++f) same = m.factors[f] == s.factors[f].name;
  if (same) return;
  auto list = [](const std::vector<std::string>& names) {
    std::string out;
    for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
    return "(" + out + ")";
  };
  std::vector<std::string> names;
  for (const Factor& f : s.factors) names.push_back(f.name);
  throw DesignError(
      what + ": the model was fitted on factors " + list(m.factors) + " but the space has " +
      list(names) +
      "; fit a model on results of this space, or pass model: nil for the seen-pair prior");
}

TuplePrediction predict_tuple(const CoverageModel* model, size_t pair_count,
                              const TupleFeatures& f) {
  TuplePrediction out;
  out.in_train = f.in_train;
  out.seen = f.seen;
  if (!model) {
    PriorValue v = prior_curve(f, pair_count);
    out.p = v.p, out.lo = v.lo, out.hi = v.hi;
    return out;
  }
  const size_t F = model->weights.size();
  double z = 0, var = 0;
  for (size_t i = 0; i < F; ++i) z += model->weights[i] * f.x[i];
  for (size_t i = 0; i < F; ++i)
    for (size_t j = 0; j < F; ++j) var += f.x[i] * model->covariance[i * F + j] * f.x[j];
  var += model->run_spread * model->run_spread;
  double half = kZ95 * std::sqrt(std::max(0.0, var));
  out.p = sigmoid(z), out.lo = sigmoid(z - half), out.hi = sigmoid(z + half);
  return out;
}

double predict_p(const CoverageModel* model, size_t pair_count, const TupleFeatures& f) {
  if (!model) return prior_p(f, pair_count);
  double z = 0;
  for (size_t i = 0; i < model->weights.size(); ++i) z += model->weights[i] * f.x[i];
  return sigmoid(z);
}

Prediction predict(const CoverageModel* model, const Space& s, const std::vector<Tuple>& train) {
  if (model) check_model_space(*model, s, "predict");
  const size_t k = s.factors.size(), P = k * (k - 1) / 2;
  CoverageCounts counts(s, train);
  Prediction out;
  out.source = model ? "fitted model" : "seen-pair prior";
  // For the OOD mean's interval: its gradient in the weights (delta method).
  std::vector<double> gradient(model ? model->weights.size() : 0, 0.0);
  double id_sum = 0, ood_sum = 0, lo_sum = 0, hi_sum = 0;
  int id_n = 0, ood_n = 0;
  for (const Tuple& t : full(s).rows) {
    TupleFeatures f = counts.features(t);
    TuplePrediction p = predict_tuple(model, P, f);
    p.tuple = t;
    if (p.in_train) {
      id_sum += p.p, ++id_n;
    } else {
      ood_sum += p.p, lo_sum += p.lo, hi_sum += p.hi, ++ood_n;
      if (model) {
        std::vector<std::string> outside = model->unobserved_in(f);
        out.extrapolated += !outside.empty();
        for (const std::string& name : outside)
          if (std::find(out.unobserved.begin(), out.unobserved.end(), name) == out.unobserved.end())
            out.unobserved.push_back(name);
      }
      for (size_t i = 0; i < gradient.size(); ++i) gradient[i] += p.p * (1 - p.p) * f.x[i];
    }
    out.tuples.push_back(p);
  }
  out.id = id_n ? id_sum / id_n : kNaN;
  out.ood = ood_n ? ood_sum / ood_n : kNaN;
  if (!ood_n) {
    out.ood_lo = out.ood_hi = kNaN;
  } else if (model) {
    const size_t F = gradient.size();
    double var = 0;
    for (size_t i = 0; i < F; ++i)
      for (size_t j = 0; j < F; ++j)
        var += gradient[i] * model->covariance[i * F + j] * gradient[j];
    // A run's shift moves every tuple's logit at once: gradient[0] (the intercept's) is its
    // derivative.
    var += model->run_spread * model->run_spread * gradient[0] * gradient[0];
    double half = kZ95 * std::sqrt(std::max(0.0, var)) / ood_n;
    out.ood_lo = std::max(0.0, out.ood - half), out.ood_hi = std::min(1.0, out.ood + half);
  } else {
    // The prior's points are not independent draws per tuple: the mean of the bounds.
    out.ood_lo = lo_sum / ood_n, out.ood_hi = hi_sum / ood_n;
  }
  return out;
}

}  // namespace tess::design
