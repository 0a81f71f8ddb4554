// covering(): option checks, optimal algebraic arrays where they apply, else IPOG followed
// by annealing, all within one time limit; reports required and excluded t-tuples.
#include "tess/design/covering.hpp"

#include <algorithm>
#include <chrono>
#include <set>

#include "anneal.hpp"
#include "coverage_table.hpp"
#include "ipog.hpp"
#include "tess/design/combinations.hpp"
#include "tess/design/galois.hpp"
#include "tess/design/orthogonal.hpp"

namespace tess::design {

namespace {

// About 0.5 GB of coverage counters; beyond that the search would not finish anyway.
constexpr double kMaxTuples = 50e6;

// Kleitman-Spencer: N rows cover all pairs of k binary columns when k <= C(N-1, ceil(N/2));
// the columns are distinct ceil(N/2)-subsets of rows 1..N-1 (row 0 is all zeros).
Array binary_pairs(int k) {
  auto choose = [](int n, int r) {
    long c = 1;
    for (int i = 1; i <= r; ++i) c = c * (n - r + i) / i;
    return c;
  };
  int n = 4;
  while (choose(n - 1, (n + 1) / 2) < k) ++n;
  Array rows(n, std::vector<int>(k, 0));
  auto subsets = combinations(n - 1, (n + 1) / 2);
  for (int c = 0; c < k; ++c)
    for (int r : subsets[c]) rows[r + 1][c] = 1;
  return rows;
}

// An array known to be the smallest possible, for uniform unconstrained spaces, or empty.
Array optimal_array(const std::vector<int>& sizes, int t, std::string& method) {
  int k = static_cast<int>(sizes.size());
  int v = sizes[0];
  for (int size : sizes)
    if (size != v) return {};
  if (k == t + 1) {
    method = "zero-sum OA over Z_" + std::to_string(v);
    return zero_sum(v, t);
  }
  bool fits = t == 2 ? k <= v + 1 : k <= static_cast<int>(bush_columns(v, t));
  if (!GaloisField::is_prime_power(v) || !fits || t > v) {
    if (v == 2 && t == 2) {
      method = "Kleitman-Spencer binary array";
      return binary_pairs(k);
    }
    return {};
  }
  method = (t == 2 ? "Bose OA over GF(" : "Bush OA over GF(") + std::to_string(v) + ")";
  Array a = t == 2 ? rao_hamming(v, 2) : bush(v, t);
  for (auto& row : a) row.resize(k);
  return a;
}

// An orthogonal array over the smallest prime power q that fits the factors, its symbols
// collapsed onto the levels: a better start than IPOG when the levels sit just below q
// (7 levels, 9 factors: 64 rows from GF(8)). Empty when no array smaller than `beat` exists.
Design collapsed_orthogonal(const Space& s, int t, size_t beat) {
  std::vector<int> sizes = s.factor_sizes();
  int k = static_cast<int>(sizes.size());
  if (t >= k) return {};
  for (int q = GaloisField::next_prime_power(*std::max_element(sizes.begin(), sizes.end()));; ++q) {
    if (!GaloisField::is_prime_power(q)) continue;
    long rows = 1;
    for (int j = 0; j < t; ++j) rows *= q;
    if (rows >= static_cast<long>(beat)) return {};
    bool fits = t == 2 ? k <= q + 1 : (t <= q && k <= static_cast<int>(bush_columns(q, t)));
    if (fits) return orthogonal(s, t, q);
  }
}

std::vector<Tuple> checked_include(const Space& s, const std::vector<Tuple>& include) {
  std::vector<Tuple> rows;
  std::set<Tuple> seen;
  for (size_t r = 0; r < include.size(); ++r) {
    const Tuple& t = include[r];
    check_row(s, t, "covering: include row " + std::to_string(r));
    if (seen.insert(t).second) rows.push_back(t);
  }
  return rows;
}

}  // namespace

CoveringResult covering_report(const Space& s, const CoveringOptions& options) {
  check_space(s);
  int k = static_cast<int>(s.factors.size()), t = options.strength;
  if (t < 1 || t > 4)
    throw DesignError("covering: strength must be 1 to 4 (got " + std::to_string(t) + ")");
  if (t > k)
    throw DesignError("covering: strength " + std::to_string(t) + " needs at least " +
                      std::to_string(t) + " factors but the space has " + std::to_string(k) +
                      "; use full(S)");
  if (!(options.time_limit >= 0))
    throw DesignError("covering: the time bound must be a number of seconds >= 0");
  if (!extendable(s, Tuple(k, kUnset)))
    throw DesignError(
        "covering: no tuple of the space satisfies every constraint; check the require clauses");
  // The coverage table holds one counter per t-tuple: sum over t-subsets of level products.
  std::vector<double> e(t + 1, 0.0);
  e[0] = 1;
  for (int v : s.factor_sizes())
    for (int j = t; j >= 1; --j) e[j] += e[j - 1] * v;
  if (e[t] > kMaxTuples)
    throw DesignError(
        "covering: strength " + std::to_string(t) + " over these " + std::to_string(k) +
        " factors means " + std::to_string(static_cast<long long>(e[t])) +
        " t-tuples to track (at most " + std::to_string(static_cast<long long>(kMaxTuples)) +
        "); lower the strength or use sample(S, n)");
  SearchLimit limit;
  limit.seconds = options.time_limit;
  limit.deadline = std::chrono::steady_clock::now() +
                   std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                       std::chrono::duration<double>(std::min(options.time_limit, 1e9)));
  limit.interrupt = options.interrupt;
  std::vector<Tuple> rows = checked_include(s, options.include);
  size_t fixed = rows.size();

  CoveringResult result;
  CoverageTable table(s, t, &limit);
  for (const Tuple& row : rows) table.add_row(row, +1);
  result.required = table.required_count();
  result.excluded = table.excluded_count();
  std::vector<int> sizes = s.factor_sizes();
  Rng rng(options.seed);

  Array known;
  if (options.constructions && s.constraints.empty() && fixed == 0)
    known = optimal_array(sizes, t, result.method);
  if (!known.empty()) {
    for (const auto& row : known) rows.push_back(row);
  } else {
    ipog(s, table, rows, fixed, rng, limit);
    result.method = "IPOG + annealing";
    if (options.constructions && s.constraints.empty() && fixed == 0) {
      Design collapsed = collapsed_orthogonal(s, t, rows.size());
      if (!collapsed.rows.empty()) {
        for (const Tuple& row : rows) table.add_row(row, -1);
        rows = collapsed.rows;
        for (const Tuple& row : rows) table.add_row(row, +1);
        result.method = "collapsed OA + annealing";
      }
    }
    result.constructed = rows.size();
    // Without constraints no array beats the product of the t largest level counts.
    std::vector<int> sorted = sizes;
    std::sort(sorted.rbegin(), sorted.rend());
    AnnealLimits limits;
    if (s.constraints.empty()) {
      limits.lower_bound = 1;
      for (int j = 0; j < t; ++j) limits.lower_bound *= sorted[j];
    }
    limits.patience =
        options.patience > 0 ? options.patience : 1000000 + 200 * table.required_count();
    result.time_bound_hit = anneal(s, table, rows, fixed, limits, limit, rng);
  }
  if (result.constructed == 0) result.constructed = rows.size();
  std::sort(rows.begin() + static_cast<long>(fixed), rows.end());

  Design& d = result.design;
  d.space = std::make_shared<const Space>(s);
  d.rows = rows;
  d.notes.push_back("strength " + std::to_string(t) + " covering array by " + result.method + ": " +
                    std::to_string(rows.size()) + " rows" +
                    (fixed ? ", " + std::to_string(fixed) + " included" : ""));
  if (result.excluded)
    d.notes.push_back(std::to_string(result.excluded) + " of " +
                      std::to_string(result.required + result.excluded) + " " + std::to_string(t) +
                      "-tuples excluded: no valid tuple contains them");
  if (result.time_bound_hit)
    d.notes.push_back(
        "the time bound ended the improvement; a longer bound may give fewer rows, and the result "
        "may then depend on machine speed");
  return result;
}

Design covering(const Space& s, const CoveringOptions& options) {
  return covering_report(s, options).design;
}

}  // namespace tess::design
