// Row elimination by annealing: drop the row that covers fewest tuples alone, then repeatedly
// copy a random uncovered t-tuple into the better of two random rows, accepting losses with
// probability exp(-delta / T) under a falling temperature, until nothing is uncovered.
// (Choosing the cheapest of all rows was measured worse: it cycles on the same few rows.)
#include "anneal.hpp"

#include <cmath>
#include <limits>

namespace tess::design {

namespace {

// Accepts a move that uncovers one more tuple with probability e^{-1/0.3} ~ 4% at the start;
// measured on CA(2,7,3) and CA(3,11,2), hotter starts only slow the search down.
constexpr double kStartTemperature = 0.3;

// The move goes to the better of this many random rows. Measured on the benchmark: 2 reaches
// CA(2,7,5) = 29 and CA(4,8,2) = 24 where 1 stops at 31 and 28; more rows only cost time.
constexpr int kCandidateRows = 2;

struct Annealer : CoveringWork {
  Tuple trial;
  std::vector<int> changed;

  // Change in uncovered count if the tuple (columns, values) were written into row r; INT_MAX
  // when the result would violate a constraint.
  int delta(size_t r, const std::vector<int>& columns, const std::vector<int>& values) {
    const Tuple& row = rows[r];
    trial = row;
    changed.clear();
    for (size_t j = 0; j < columns.size(); ++j)
      if (row[columns[j]] != values[j])
        trial[columns[j]] = values[j], changed.push_back(columns[j]);
    if (!s.constraints.empty() && !s.valid(trial)) return std::numeric_limits<int>::max();
    int d = 0;
    for (size_t a = 0; a < changed.size(); ++a)
      for (int i : table.subsets_of(changed[a])) {
        bool counted = false;  // a subset holding two changed columns is visited once
        for (size_t b = 0; b < a && !counted; ++b)
          for (int col : table.subset(i)) counted = counted || col == changed[b];
        if (counted) continue;
        long before = table.index(i, row), after = table.index(i, trial);
        if (table.required(before) && table.count(before) == 1) ++d;
        if (table.required(after) && table.count(after) == 0) --d;
      }
    return d;
  }

  void write(size_t r, const std::vector<int>& columns, const std::vector<int>& values) {
    for (size_t j = 0; j < columns.size(); ++j)
      if (rows[r][columns[j]] != values[j]) table.change_cell(rows[r], columns[j], values[j]);
  }

  // The mutable row whose removal uncovers the fewest tuples.
  size_t weakest() {
    size_t best = fixed;
    long best_unique = std::numeric_limits<long>::max();
    for (size_t r = fixed; r < rows.size(); ++r) {
      long unique = 0;
      for (size_t i = 0; i < table.subset_count(); ++i) {
        long id = table.index(i, rows[r]);
        if (table.required(id) && table.count(id) == 1) ++unique;
      }
      if (unique < best_unique) best = r, best_unique = unique;
    }
    return best;
  }
};

}  // namespace

bool anneal(const Space& s, CoverageTable& table, std::vector<Tuple>& rows, size_t fixed,
            const AnnealLimits& limits, const SearchLimit& limit, Rng& rng) {
  table.track_uncovered();
  Annealer a{{s, table, rows, fixed, rng, limit}, {}, {}};
  std::vector<Tuple> best = rows;
  bool time_hit = false;
  while (rows.size() > fixed && rows.size() > limits.lower_bound && !time_hit) {
    size_t drop = a.weakest();
    table.add_row(rows[drop], -1);
    rows.erase(rows.begin() + static_cast<long>(drop));
    bool repaired = false;
    for (long move = 0; move < limits.patience; ++move) {
      if (table.uncovered() == 0) {
        repaired = true;
        break;
      }
      if ((move & 1023) == 0) {
        limit.check(nullptr);
        if (limit.out_of_time()) {
          time_hit = true;
          break;
        }
      }
      long id = table.uncovered_list()[rng.below(table.uncovered_list().size())];
      const std::vector<int>& columns = table.subset(table.subset_of(id));
      std::vector<int> values = table.values_of(id);
      size_t pick = fixed + rng.below(rows.size() - fixed);
      int d = a.delta(pick, columns, values);
      for (int extra = 1; extra < kCandidateRows; ++extra) {
        size_t other = fixed + rng.below(rows.size() - fixed);
        int d_other = a.delta(other, columns, values);
        if (d_other < d) d = d_other, pick = other;
      }
      if (d == std::numeric_limits<int>::max()) continue;
      double temperature =
          kStartTemperature * (1.0 - static_cast<double>(move) / limits.patience) + 0.01;
      if (d <= 0 || rng.uniform() < std::exp(-d / temperature)) a.write(pick, columns, values);
    }
    if (table.uncovered() == 0) repaired = true;
    if (!repaired) break;
    best = rows;
  }
  // Put the best complete array back, and the table with it.
  for (const Tuple& row : rows) table.add_row(row, -1);
  rows = best;
  for (const Tuple& row : rows) table.add_row(row, +1);
  return time_hit;
}

}  // namespace tess::design
