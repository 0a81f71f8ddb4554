// Internal: every t-tuple of a space as one flat index, with how many rows cover it and
// whether any valid tuple contains it. Rows may hold kUnset; a tuple counts once all its
// columns are set.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <vector>

#include "tess/design/rng.hpp"
#include "tess/design/space.hpp"

namespace tess::design {

// When a covering search must stop: its wall-clock deadline, or Ctrl-C (a flag the caller's
// signal handler sets). Checked every few thousand steps, so it stops within a fraction of a
// second.
struct SearchLimit {
  std::chrono::steady_clock::time_point deadline = std::chrono::steady_clock::time_point::max();
  double seconds = 0;  // the limit as given, for messages
  const std::atomic<bool>* interrupt = nullptr;

  bool out_of_time() const { return std::chrono::steady_clock::now() > deadline; }
  // Throws DesignError on Ctrl-C (clearing the flag) and, when `phase` is not null, when time
  // is up: a construction cannot stop halfway and still give a covering array.
  void check(const char* phase) const;
};

class CoverageTable {
 public:
  CoverageTable(const Space& s, int strength, const SearchLimit* limit = nullptr);

  int strength() const { return t_; }
  size_t subset_count() const { return subsets_.size(); }
  const std::vector<int>& subset(size_t i) const { return subsets_[i]; }
  // The subsets holding column c, with c's position in each.
  const std::vector<int>& subsets_of(int c) const { return by_column_[c]; }
  // Flat indices of subset i's tuples: [begin(i), end(i)).
  long begin(size_t i) const { return offset_[i]; }
  long end(size_t i) const { return offset_[i + 1]; }
  long total() const { return static_cast<long>(count_.size()); }
  long required_count() const { return required_count_; }
  long excluded_count() const { return total() - required_count_; }
  bool required(long id) const { return required_[id]; }
  int count(long id) const { return count_[id]; }
  long uncovered() const { return uncovered_; }

  // Index of row's values on subset i, or -1 when one of them is unset.
  long index(size_t i, const Tuple& row) const;
  // Subset and values of a flat index (values in the subset's column order).
  size_t subset_of(long id) const;
  std::vector<int> values_of(long id) const;

  // Adds (+1) or removes (-1) every complete tuple of a row.
  void add_row(const Tuple& row, int delta);
  // Updates counts for the subsets holding column c after row[c] changed from `old_value`.
  void change_cell(Tuple& row, int c, int new_value);

  // Optional upkeep of the uncovered required tuples as an indexable set (for annealing).
  void track_uncovered();
  const std::vector<long>& uncovered_list() const { return uncovered_list_; }

 private:
  void bump(long id, int delta);

  int t_;
  std::vector<std::vector<int>> subsets_;
  std::vector<std::vector<long>> radix_;  // per subset: multiplier of each column's value
  std::vector<long> offset_;              // per subset: first flat index; one extra at the end
  std::vector<std::vector<int>> by_column_;
  std::vector<int> sizes_;
  std::vector<uint8_t> required_;
  std::vector<uint32_t> count_;
  long required_count_ = 0;
  long uncovered_ = 0;
  bool tracking_ = false;
  std::vector<long> uncovered_list_;
  std::vector<int32_t> position_;  // index in uncovered_list_, or -1
};

// What the construction and the improvement both work on: the space, the coverage counts, the
// rows (the first `fixed` of them forced by the caller) and the seeded random source.
struct CoveringWork {
  const Space& s;
  CoverageTable& table;
  std::vector<Tuple>& rows;
  size_t fixed;
  Rng& rng;
  const SearchLimit& limit;
};

}  // namespace tess::design
