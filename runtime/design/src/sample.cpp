// sample() and cover_pairs(): random choices from the valid tuples, all through one seeded Rng.
#include "tess/design/sample.hpp"

#include <algorithm>
#include <limits>
#include <map>
#include <numeric>
#include <set>

#include "tess/design/basic.hpp"
#include "tess/design/rng.hpp"

namespace tess::design {

namespace {

constexpr size_t kPoolLimit = 2'000'000;

std::vector<Tuple> valid_pool(const Space& s, const std::string& what) {
  check_space(s);  // so that the only error full() can raise below is the size limit
  try {
    return full(s, kPoolLimit).rows;
  } catch (const DesignError&) {
    throw DesignError(what + ": the space has more than " + std::to_string(kPoolLimit) +
                      " valid tuples to draw from; use covering(S, strength: 2) instead");
  }
}

// Levels of each factor that some valid tuple uses; covering them is the marginal goal.
std::vector<std::set<int>> used_levels(const Space& s, const std::vector<Tuple>& pool) {
  std::vector<std::set<int>> used(s.factors.size());
  for (const Tuple& t : pool)
    for (size_t f = 0; f < t.size(); ++f) used[f].insert(t[f]);
  return used;
}

bool covers_marginals(const std::vector<Tuple>& chosen, const std::vector<std::set<int>>& used) {
  for (size_t f = 0; f < used.size(); ++f) {
    std::set<int> have;
    for (const Tuple& t : chosen) have.insert(t[f]);
    if (have.size() != used[f].size()) return false;
  }
  return true;
}

// The first n entries of a seeded partial Fisher-Yates shuffle of 0..size-1.
std::vector<size_t> draw(Rng& rng, size_t size, size_t n) {
  std::vector<size_t> index(size);
  std::iota(index.begin(), index.end(), 0);
  for (size_t i = 0; i < n; ++i) std::swap(index[i], index[i + rng.below(size - i)]);
  index.resize(n);
  return index;
}

// Greedy: repeatedly take the tuple (in a shuffled order) that adds the most unseen levels.
std::vector<size_t> greedy_marginals(Rng& rng, const std::vector<Tuple>& pool,
                                     const std::vector<std::set<int>>& used) {
  std::vector<size_t> order = draw(rng, pool.size(), pool.size());
  std::vector<std::set<int>> missing = used;
  std::vector<size_t> chosen;
  while (true) {
    size_t best = pool.size();
    size_t best_gain = 0;
    for (size_t i : order) {
      size_t gain = 0;
      for (size_t f = 0; f < missing.size(); ++f) gain += missing[f].count(pool[i][f]);
      if (gain > best_gain) best = i, best_gain = gain;
    }
    if (best == pool.size()) return chosen;
    chosen.push_back(best);
    for (size_t f = 0; f < missing.size(); ++f) missing[f].erase(pool[best][f]);
  }
}

Design from_indices(const Space& s, const std::vector<Tuple>& pool, std::vector<size_t> index) {
  std::sort(index.begin(), index.end());
  Design d;
  d.space = std::make_shared<const Space>(s);
  for (size_t i : index) d.rows.push_back(pool[i]);
  return d;
}

// Unevenness of a set of tuples: sums of squared use counts (smaller when counts are even,
// since the totals are fixed), levels weighted above level pairs; the (a, b) pairs are the
// caller's to choose and are left out.
class Balance {
 public:
  Balance(const Space& s, int a, int b, size_t size)
      : k_(static_cast<int>(s.factors.size())),
        a_(a),
        b_(b),
        weight_(static_cast<long>(size * size) * k_ * k_ + 1) {
    level_.resize(k_);
    for (int f = 0; f < k_; ++f) level_[f].assign(s.factors[f].levels.size(), 0);
  }
  void add(const Tuple& t, int delta) {
    for (int f = 0; f < k_; ++f) level_[f][t[f]] += delta;
    for (int f = 0; f < k_; ++f)
      for (int g = f + 1; g < k_; ++g)
        if (!((f == a_ && g == b_) || (f == b_ && g == a_))) pair_[{f, g, t[f], t[g]}] += delta;
  }
  long cost() const {
    long levels = 0, pairs = 0;
    for (const auto& counts : level_)
      for (long n : counts) levels += n * n;
    for (const auto& entry : pair_) pairs += static_cast<long>(entry.second) * entry.second;
    return weight_ * levels + pairs;
  }

 private:
  int k_, a_, b_;
  long weight_;
  std::vector<std::vector<long>> level_;
  std::map<std::vector<int>, int> pair_;
};

}  // namespace

SampleCover parse_sample_cover(const std::string& text) {
  if (text == "marginals") return SampleCover::Marginals;
  if (text == "none") return SampleCover::None;
  throw DesignError("sample: cover must be \"marginals\" or \"none\", not \"" + text + "\"");
}

Design sample(const Space& s, size_t n, SampleCover cover, uint64_t seed) {
  std::vector<Tuple> pool = valid_pool(s, "sample");
  if (n > pool.size())
    throw DesignError("sample: asked for " + std::to_string(n) + " tuples but the space has only " +
                      std::to_string(pool.size()) + " valid ones; use full(S)");
  Rng rng(seed);
  if (cover == SampleCover::None) return from_indices(s, pool, draw(rng, pool.size(), n));
  std::vector<std::set<int>> used = used_levels(s, pool);
  for (size_t f = 0; f < used.size(); ++f)
    if (used[f].size() > n)
      throw DesignError("sample: " + std::to_string(n) + " tuples cannot cover the " +
                        std::to_string(used[f].size()) + " levels of factor '" + s.factors[f].name +
                        "'; ask for at least " + std::to_string(used[f].size()) +
                        " or use cover: \"none\"");
  // Rejection first: a uniformly random n-set that happens to cover every level.
  for (int attempt = 0; attempt < 2000; ++attempt) {
    std::vector<size_t> index = draw(rng, pool.size(), n);
    std::vector<Tuple> chosen;
    for (size_t i : index) chosen.push_back(pool[i]);
    if (covers_marginals(chosen, used)) return from_indices(s, pool, index);
  }
  // Otherwise build a covering core greedily and fill the rest at random.
  size_t smallest = std::numeric_limits<size_t>::max();
  for (int attempt = 0; attempt < 50; ++attempt) {
    std::vector<size_t> core = greedy_marginals(rng, pool, used);
    smallest = std::min(smallest, core.size());
    if (core.size() > n) continue;
    std::set<size_t> taken(core.begin(), core.end());
    std::vector<size_t> rest;
    for (size_t i = 0; i < pool.size(); ++i)
      if (!taken.count(i)) rest.push_back(i);
    for (size_t i : draw(rng, rest.size(), n - core.size())) core.push_back(rest[i]);
    Design d = from_indices(s, pool, core);
    d.notes.push_back("built greedily: random draws rarely covered every level with " +
                      std::to_string(n) + " tuples");
    return d;
  }
  throw DesignError("sample: could not cover every level with " + std::to_string(n) +
                    " tuples (the smallest set found has " + std::to_string(smallest) +
                    "); ask for more tuples or use cover: \"none\"");
}

Design cover_pairs(const Space& s, const std::vector<std::string>& factors, size_t distinct,
                   size_t size, uint64_t seed) {
  check_space(s);
  std::vector<std::string> names;
  for (const Factor& f : s.factors) names.push_back(f.name);
  if (factors.size() != 2)
    throw DesignError("cover_pairs: name exactly two factors, e.g. [\"o1\", \"c2\"] (got " +
                      std::to_string(factors.size()) + ")");
  int a = s.find_factor(factors[0]), b = s.find_factor(factors[1]);
  for (int i = 0; i < 2; ++i)
    if ((i ? b : a) < 0)
      throw DesignError("cover_pairs: unknown factor '" + factors[i] + "'" +
                        did_you_mean(factors[i], names));
  if (a == b)
    throw DesignError("cover_pairs: the two factors must differ (both are '" + factors[0] + "')");
  std::vector<Tuple> pool = valid_pool(s, "cover_pairs");
  std::map<std::pair<int, int>, std::vector<size_t>> by_pair;
  for (size_t i = 0; i < pool.size(); ++i) by_pair[{pool[i][a], pool[i][b]}].push_back(i);
  std::string which = "(" + factors[0] + ", " + factors[1] + ")";
  if (distinct < 1 || distinct > by_pair.size())
    throw DesignError("cover_pairs: distinct must be 1 to " + std::to_string(by_pair.size()) +
                      ", the number of valid " + which + " pairs (got " + std::to_string(distinct) +
                      ")");
  if (size < distinct)
    throw DesignError("cover_pairs: size " + std::to_string(size) + " cannot show " +
                      std::to_string(distinct) + " distinct " + which +
                      " pairs; ask for size >= distinct");
  Rng rng(seed);

  // Pairs spread over both factors' levels: the least used level of each side first.
  std::vector<std::pair<int, int>> candidates;
  for (const auto& entry : by_pair) candidates.push_back(entry.first);
  rng.shuffle(candidates);
  std::map<int, int> use_a, use_b;
  std::vector<std::pair<int, int>> pairs;
  while (pairs.size() < distinct) {
    size_t best = 0;
    int best_score = std::numeric_limits<int>::max();
    for (size_t i = 0; i < candidates.size(); ++i) {
      int score = use_a[candidates[i].first] + use_b[candidates[i].second];
      if (score < best_score) best = i, best_score = score;
    }
    pairs.push_back(candidates[best]);
    ++use_a[candidates[best].first];
    ++use_b[candidates[best].second];
    candidates.erase(candidates.begin() + static_cast<long>(best));
  }

  // Each pair gets size / distinct tuples (the remainder to random pairs), within capacity.
  std::vector<size_t> quota(distinct, size / distinct);
  std::vector<size_t> extra = draw(rng, distinct, size % distinct);
  for (size_t i : extra) ++quota[i];
  size_t spill = 0;
  for (size_t i = 0; i < distinct; ++i) {
    size_t cap = by_pair[pairs[i]].size();
    if (quota[i] > cap) spill += quota[i] - cap, quota[i] = cap;
  }
  for (size_t i = 0; i < distinct && spill; ++i) {
    size_t room = by_pair[pairs[i]].size() - quota[i], add = std::min(room, spill);
    quota[i] += add, spill -= add;
  }
  if (spill)
    throw DesignError("cover_pairs: the " + std::to_string(distinct) + " chosen " + which +
                      " pairs have only " + std::to_string(size - spill) +
                      " valid tuples between them; ask for a smaller size or more pairs");

  // Fill round-robin with random tuples of each pair, then swap tuples within a pair while
  // that makes the other factors' levels (first) and level pairs (second) more even.
  std::vector<size_t> chosen;
  std::vector<std::vector<size_t>> options(distinct);
  for (size_t i = 0; i < distinct; ++i) {
    options[i] = by_pair[pairs[i]];
    rng.shuffle(options[i]);
    for (size_t j = 0; j < quota[i]; ++j) chosen.push_back(options[i][j]);
  }
  Balance balance(s, a, b, size);
  for (size_t j : chosen) balance.add(pool[j], +1);
  std::set<size_t> in(chosen.begin(), chosen.end());
  for (bool improved = true; improved;) {
    improved = false;
    for (size_t c = 0; c < chosen.size(); ++c) {
      const Tuple& old = pool[chosen[c]];
      size_t group =
          std::find(pairs.begin(), pairs.end(), std::make_pair(old[a], old[b])) - pairs.begin();
      for (size_t j : options[group]) {
        if (in.count(j)) continue;
        long before = balance.cost();
        balance.add(pool[chosen[c]], -1);
        balance.add(pool[j], +1);
        if (balance.cost() < before) {
          in.erase(chosen[c]);
          in.insert(j);
          chosen[c] = j;
          improved = true;
          break;
        }
        balance.add(pool[j], -1);
        balance.add(pool[chosen[c]], +1);
      }
    }
  }
  Design d = from_indices(s, pool, chosen);
  d.notes.push_back(std::to_string(distinct) + " of " + std::to_string(by_pair.size()) + " valid " +
                    which + " pairs appear");
  return d;
}

}  // namespace tess::design
