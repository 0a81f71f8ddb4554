// recommend(): a local search over sets of valid tuples. The covering engine's coverage tables
// (strength 2 for pairs, strength 1 for levels) keep the training counts as rows come and go,
// and the objective reads every candidate's features from them.
#include "tess/design/recommend.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <set>

#include "coverage_table.hpp"
#include "tess/design/basic.hpp"
#include "tess/design/rng.hpp"

namespace tess::design {

namespace {

constexpr size_t kPoolLimit = 200'000;
constexpr int kMaxPasses = 50;
constexpr double kGain = 1e-12;  // an improvement smaller than this is rounding

class Search {
 public:
  Search(const Space& s, const CoverageModel* model, std::vector<Tuple> pool)
      : model_(model),
        pool_(std::move(pool)),
        pairs_(s, 2),
        levels_(s, 1),
        in_train_(pool_.size(), 0),
        pair_counts_(pairs_.subset_count()),
        level_counts_(levels_.subset_count()) {
    // Each pool tuple's flat pair and level indices, found once.
    for (const Tuple& t : pool_) {
      for (size_t p = 0; p < pairs_.subset_count(); ++p) pair_ids_.push_back(pairs_.index(p, t));
      for (size_t f = 0; f < levels_.subset_count(); ++f) level_ids_.push_back(levels_.index(f, t));
    }
  }

  void add(size_t i, int delta) {
    pairs_.add_row(pool_[i], delta);
    levels_.add_row(pool_[i], delta);
    in_train_[i] += delta;
  }

  // Mean predicted success over the pool tuples outside training (NaN when none is).
  double objective() {
    const size_t P = pair_counts_.size(), k = level_counts_.size();
    double sum = 0;
    size_t n = 0;
    for (size_t i = 0; i < pool_.size(); ++i) {
      if (in_train_[i]) continue;
      if (model_) {
        for (size_t p = 0; p < P; ++p) pair_counts_[p] = pairs_.count(pair_ids_[i * P + p]);
        for (size_t f = 0; f < k; ++f) level_counts_[f] = levels_.count(level_ids_[i * k + f]);
        make_features(pair_counts_, level_counts_, false, features_);
      } else {
        // The prior reads only the seen pairs and unseen levels: skip the feature vector.
        features_.seen = features_.unseen_levels = 0;
        for (size_t p = 0; p < P; ++p) features_.seen += pairs_.count(pair_ids_[i * P + p]) > 0;
        for (size_t f = 0; f < k; ++f)
          features_.unseen_levels += levels_.count(level_ids_[i * k + f]) == 0;
      }
      sum += predict_p(model_, P, features_);
      ++n;
    }
    return n ? sum / n : std::numeric_limits<double>::quiet_NaN();
  }

 private:
  const CoverageModel* model_;
  std::vector<Tuple> pool_;
  CoverageTable pairs_, levels_;
  std::vector<int> in_train_;
  std::vector<long> pair_ids_, level_ids_;  // [tuple * P + pair], [tuple * k + factor]
  std::vector<int> pair_counts_, level_counts_;
  TupleFeatures features_;
};

// Swaps chosen[r] for an unchosen candidate whenever that raises the objective, until a
// whole pass changes nothing. Returns the final objective.
double improve(Search& search, std::vector<size_t>& chosen, const std::vector<size_t>& candidates,
               Rng& rng) {
  std::set<size_t> in(chosen.begin(), chosen.end());
  double best = search.objective();
  for (int pass = 0; pass < kMaxPasses; ++pass) {
    bool improved = false;
    for (size_t r = 0; r < chosen.size(); ++r) {
      std::vector<size_t> order = candidates;
      rng.shuffle(order);
      for (size_t c : order) {
        if (in.count(c)) continue;
        search.add(chosen[r], -1);
        search.add(c, +1);
        double value = search.objective();
        if (value > best + kGain) {
          in.erase(chosen[r]);
          in.insert(c);
          chosen[r] = c;
          best = value;
          improved = true;
          break;
        }
        search.add(c, -1);
        search.add(chosen[r], +1);
      }
    }
    if (!improved) break;
  }
  return best;
}

}  // namespace

Recommendation recommend(const Space& s, const RecommendOptions& o) {
  check_space(s);
  std::vector<Tuple> pool;
  try {
    pool = full(s, kPoolLimit).rows;
  } catch (const DesignError&) {
    throw DesignError("recommend: the space has more than " + std::to_string(kPoolLimit) +
                      " valid tuples to choose from; recommend on a subspace (project) instead");
  }
  if (o.model) check_model_space(*o.model, s, "recommend");
  std::set<Tuple> given;
  for (size_t i = 0; i < o.given.size(); ++i) {
    check_row(s, o.given[i], "given row " + std::to_string(i));
    given.insert(o.given[i]);
  }
  const size_t open = pool.size() - given.size();
  if (o.budget < 1)
    throw DesignError("recommend: budget must be 1 or more, got " + std::to_string(o.budget));
  if (o.budget > open)
    throw DesignError("recommend: budget " + std::to_string(o.budget) + " is more than the " +
                      std::to_string(open) + " valid tuples" +
                      (given.empty() ? std::string() : " outside given") + "; ask for at most " +
                      std::to_string(open));

  Search search(s, o.model, pool);
  std::vector<size_t> candidates;
  for (size_t i = 0; i < pool.size(); ++i) {
    if (given.count(pool[i]))
      search.add(i, +1);
    else
      candidates.push_back(i);
  }
  Recommendation out;
  out.given_ood = given.empty() ? std::numeric_limits<double>::quiet_NaN() : search.objective();
  Rng rng(o.seed);

  // Greedy: add the tuple that raises the objective most (ties to the earlier in a shuffle).
  std::vector<size_t> chosen;
  std::set<size_t> in;
  for (size_t step = 0; step < o.budget; ++step) {
    std::vector<size_t> order = candidates;
    rng.shuffle(order);
    size_t best = pool.size();
    double best_value = -1;
    for (size_t c : order) {
      if (in.count(c)) continue;
      search.add(c, +1);
      double value = search.objective();
      if (std::isnan(value)) value = 0;  // every tuple chosen: nothing left to predict
      search.add(c, -1);
      if (value > best_value + kGain) best = c, best_value = value;
    }
    search.add(best, +1);
    chosen.push_back(best);
    in.insert(best);
  }
  double best_value = open > o.budget ? improve(search, chosen, candidates, rng) : 0.0;
  std::vector<size_t> best_set = chosen;
  for (size_t c : chosen) search.add(c, -1);

  // Random starts: the greedy set can sit in a local optimum that swaps do not leave.
  for (int start = 0; start < o.restarts && open > o.budget; ++start) {
    std::vector<size_t> order = candidates;
    rng.shuffle(order);
    chosen.assign(order.begin(), order.begin() + static_cast<long>(o.budget));
    for (size_t c : chosen) search.add(c, +1);
    double value = improve(search, chosen, candidates, rng);
    if (value > best_value + kGain) best_value = value, best_set = chosen;
    for (size_t c : chosen) search.add(c, -1);
  }

  std::sort(best_set.begin(), best_set.end());
  out.design.space = std::make_shared<const Space>(s);
  for (size_t i : best_set) out.design.rows.push_back(pool[i]);
  out.predicted_ood = open > o.budget ? best_value : std::numeric_limits<double>::quiet_NaN();
  return out;
}

}  // namespace tess::design
