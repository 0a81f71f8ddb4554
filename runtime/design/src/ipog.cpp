// IPOG: columns are added one at a time (most levels first); each existing row takes the level
// that covers the most new t-tuples (horizontal growth), then leftover t-tuples go into rows
// with free cells or into new rows (vertical growth). Free cells are filled at the end.
#include "ipog.hpp"

#include <algorithm>
#include <numeric>

#include "tess/design/design.hpp"

namespace tess::design {

namespace {

constexpr const char* kPhase = "building a first complete array (IPOG)";

struct Builder : CoveringWork {
  bool constrained = !s.constraints.empty();

  bool can_set(const Tuple& row, int c, int v) {
    if (!constrained) return true;
    Tuple trial = row;
    trial[c] = v;
    return extendable(s, trial);
  }

  // Uncovered required tuples row would gain if column c took level v.
  int gain(Tuple& row, int c, int v) {
    int before = row[c];
    row[c] = v;
    int g = 0;
    for (int i : table.subsets_of(c)) {
      long id = table.index(i, row);
      if (id >= 0 && table.required(id) && table.count(id) == 0) ++g;
    }
    row[c] = before;
    return g;
  }

  void horizontal(int c) {
    int levels = static_cast<int>(s.factors[c].levels.size());
    std::vector<int> order(levels);
    for (size_t r = fixed; r < rows.size(); ++r) {
      limit.check(kPhase);
      if (rows[r][c] != kUnset) continue;
      std::iota(order.begin(), order.end(), 0);
      rng.shuffle(order);
      int best = -1, best_gain = 0;
      for (int v : order) {
        int g = gain(rows[r], c, v);
        if (g > best_gain && can_set(rows[r], c, v)) best = v, best_gain = g;
      }
      if (best >= 0) table.change_cell(rows[r], c, best);
    }
  }

  // Puts the tuple into the first row that leaves its cells free or equal, else a new row.
  void place(const std::vector<int>& columns, const std::vector<int>& values) {
    for (size_t r = fixed; r < rows.size(); ++r) {
      Tuple& row = rows[r];
      bool fits = true;
      for (size_t j = 0; j < columns.size() && fits; ++j)
        fits = row[columns[j]] == kUnset || row[columns[j]] == values[j];
      if (!fits) continue;
      if (constrained) {
        Tuple trial = row;
        for (size_t j = 0; j < columns.size(); ++j) trial[columns[j]] = values[j];
        if (!extendable(s, trial)) continue;
      }
      for (size_t j = 0; j < columns.size(); ++j)
        if (row[columns[j]] == kUnset) table.change_cell(row, columns[j], values[j]);
      return;
    }
    rows.push_back(Tuple(s.factors.size(), kUnset));
    for (size_t j = 0; j < columns.size(); ++j)
      table.change_cell(rows.back(), columns[j], values[j]);
  }

  void vertical(int c, const std::vector<bool>& done) {
    for (int i : table.subsets_of(c)) {
      const std::vector<int>& columns = table.subset(i);
      bool ready = true;
      for (int col : columns) ready = ready && done[col];
      if (!ready) continue;
      for (long id = table.begin(i); id < table.end(i); ++id) {
        if ((id & 1023) == 0) limit.check(kPhase);
        if (table.required(id) && table.count(id) == 0) place(columns, table.values_of(id));
      }
    }
  }

  void fill() {
    for (size_t r = fixed; r < rows.size(); ++r) {
      limit.check(kPhase);
      for (size_t c = 0; c < rows[r].size(); ++c) {
        if (rows[r][c] != kUnset) continue;
        std::vector<int> order(s.factors[c].levels.size());
        std::iota(order.begin(), order.end(), 0);
        rng.shuffle(order);
        for (int v : order)
          if (can_set(rows[r], static_cast<int>(c), v)) {
            table.change_cell(rows[r], static_cast<int>(c), v);
            break;
          }
      }
    }
  }
};

}  // namespace

void ipog(const Space& s, CoverageTable& table, std::vector<Tuple>& rows, size_t fixed, Rng& rng,
          const SearchLimit& limit) {
  int k = static_cast<int>(s.factors.size());
  std::vector<int> order(k);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return s.factors[a].levels.size() > s.factors[b].levels.size();
  });
  Builder b{{s, table, rows, fixed, rng, limit}};
  std::vector<bool> done(k, false);
  for (int p = 0; p < k; ++p) {
    int c = order[p];
    done[c] = true;
    if (p + 1 < table.strength()) continue;
    b.horizontal(c);
    b.vertical(c, done);
  }
  b.fill();
}

}  // namespace tess::design
