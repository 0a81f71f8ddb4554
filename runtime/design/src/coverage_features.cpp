// A tuple's coverage features against a training set: pair and level counts, then the vector.
#include <algorithm>
#include <cmath>

#include "tess/design/coverage_model.hpp"

namespace tess::design {

namespace {

// log(n) and log(1 + n) of the small counts a training set gives, computed once: searches
// evaluate millions of features.
constexpr int kTabled = 256;

double log_count(int n) {
  static const std::vector<double> table = [] {
    std::vector<double> t(kTabled);
    for (int i = 1; i < kTabled; ++i) t[i] = std::log(static_cast<double>(i));
    return t;
  }();
  return n < kTabled ? table[n] : std::log(static_cast<double>(n));
}

double log1p_count(int n) {
  static const std::vector<double> table = [] {
    std::vector<double> t(kTabled);
    for (int i = 0; i < kTabled; ++i) t[i] = std::log1p(static_cast<double>(i));
    return t;
  }();
  return n < kTabled ? table[n] : std::log1p(static_cast<double>(n));
}

}  // namespace

size_t feature_count(size_t factors) { return 5 + factors * (factors - 1) / 2; }

std::vector<std::string> feature_names(const std::vector<std::string>& factors) {
  std::vector<std::string> out = {"intercept", "in_train"};
  for (size_t f = 0; f < factors.size(); ++f)
    for (size_t g = f + 1; g < factors.size(); ++g)
      out.push_back("seen (" + factors[f] + ", " + factors[g] + ")");
  out.push_back("pair repeats");
  out.push_back("level frequency");
  out.push_back("unseen levels");
  return out;
}

CoverageCounts::CoverageCounts(const Space& s, const std::vector<Tuple>& train)
    : sizes_(s.factor_sizes()) {
  const int k = static_cast<int>(sizes_.size());
  for (int f = 0; f < k; ++f)
    for (int g = f + 1; g < k; ++g) pairs_.push_back({f, g});
  for (const auto& [f, g] : pairs_)
    pair_count_.emplace_back(static_cast<size_t>(sizes_[f]) * sizes_[g], 0);
  for (int f = 0; f < k; ++f) level_count_.emplace_back(sizes_[f], 0);
  for (const Tuple& t : train) {
    for (size_t p = 0; p < pairs_.size(); ++p)
      ++pair_count_[p][t[pairs_[p].first] * sizes_[pairs_[p].second] + t[pairs_[p].second]];
    for (int f = 0; f < k; ++f) ++level_count_[f][t[f]];
  }
  train_sorted_ = train;
  std::sort(train_sorted_.begin(), train_sorted_.end());
}

TupleFeatures make_features(const std::vector<int>& pair_counts,
                            const std::vector<int>& level_counts, bool in_train) {
  TupleFeatures out;
  make_features(pair_counts, level_counts, in_train, out);
  return out;
}

void make_features(const std::vector<int>& pair_counts, const std::vector<int>& level_counts,
                   bool in_train, TupleFeatures& out) {
  const size_t k = level_counts.size(), P = pair_counts.size();
  out.x.assign(feature_count(k), 0.0);
  out.in_train = in_train;
  out.seen = 0;
  out.unseen_levels = 0;
  out.x[0] = 1;
  out.x[1] = in_train ? 1 : 0;
  double repeats = 0;
  for (size_t p = 0; p < P; ++p)
    if (pair_counts[p] > 0) {
      out.x[2 + p] = 1;
      ++out.seen;
      repeats += log_count(pair_counts[p]);
    }
  out.x[2 + P] = P ? repeats / P : 0.0;
  double levels = 0;
  for (size_t f = 0; f < k; ++f) {
    levels += log1p_count(level_counts[f]);
    out.unseen_levels += level_counts[f] == 0;
  }
  out.x[3 + P] = levels / k;
  out.x[4 + P] = static_cast<double>(out.unseen_levels) / k;
}

TupleFeatures CoverageCounts::features(const Tuple& t) const {
  std::vector<int> pairs(pairs_.size()), levels(sizes_.size());
  for (size_t p = 0; p < pairs_.size(); ++p)
    pairs[p] = pair_count_[p][t[pairs_[p].first] * sizes_[pairs_[p].second] + t[pairs_[p].second]];
  for (size_t f = 0; f < sizes_.size(); ++f) levels[f] = level_count_[f][t[f]];
  return make_features(pairs, levels,
                       std::binary_search(train_sorted_.begin(), train_sorted_.end(), t));
}

}  // namespace tess::design
