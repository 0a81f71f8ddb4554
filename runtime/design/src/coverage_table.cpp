// Flat t-tuple indexing and the extendability test that decides which t-tuples are required.
#include "coverage_table.hpp"

#include <algorithm>
#include <cstdio>
#include <map>

#include "tess/design/combinations.hpp"
#include "tess/design/design.hpp"
#include "tess/design/error.hpp"

namespace tess::design {

void SearchLimit::check(const char* phase) const {
  if (interrupt && interrupt->load(std::memory_order_relaxed)) {
    const_cast<std::atomic<bool>*>(interrupt)->store(false);
    throw DesignError("covering: interrupted");
  }
  if (phase && out_of_time()) {
    char shown[32];
    std::snprintf(shown, sizeof shown, "%g", seconds);
    throw DesignError(std::string("covering: time_limit ") + shown + " s ran out while " + phase +
                      "; raise time_limit, lower the strength, or use sample(S, n)");
  }
}

CoverageTable::CoverageTable(const Space& s, int strength, const SearchLimit* limit)
    : t_(strength), sizes_(s.factor_sizes()) {
  int k = static_cast<int>(s.factors.size());
  subsets_ = combinations(k, t_);
  by_column_.assign(k, {});
  long next = 0;
  for (size_t i = 0; i < subsets_.size(); ++i) {
    offset_.push_back(next);
    std::vector<long> radix(t_);
    long block = 1;
    for (int j = t_ - 1; j >= 0; --j) {
      radix[j] = block;
      block *= sizes_[subsets_[i][j]];
    }
    radix_.push_back(radix);
    next += block;
    for (int c : subsets_[i]) by_column_[c].push_back(static_cast<int>(i));
  }
  offset_.push_back(next);
  count_.assign(next, 0);
  required_.assign(next, 1);
  required_count_ = next;
  if (!s.constraints.empty()) {
    // Extendability depends only on the constrained factors, so memoise on that projection.
    std::vector<int> constrained;
    for (const Constraint& c : s.constraints)
      for (int f : Space::factors_of(c)) constrained.push_back(f);
    std::sort(constrained.begin(), constrained.end());
    constrained.erase(std::unique(constrained.begin(), constrained.end()), constrained.end());
    std::map<Tuple, bool> memo;
    Tuple partial(k, kUnset);
    for (long id = 0; id < next; ++id) {
      if (limit && (id & 0xffff) == 0) limit->check("finding the valid t-tuples");
      size_t i = subset_of(id);
      std::vector<int> v = values_of(id);
      std::fill(partial.begin(), partial.end(), kUnset);
      for (int j = 0; j < t_; ++j) partial[subsets_[i][j]] = v[j];
      Tuple key;
      for (int f : constrained) key.push_back(partial[f]);
      auto it = memo.find(key);
      bool ok =
          it != memo.end() ? it->second : memo.emplace(key, extendable(s, partial)).first->second;
      if (!ok) {
        required_[id] = 0;
        --required_count_;
      }
    }
  }
  uncovered_ = required_count_;
}

long CoverageTable::index(size_t i, const Tuple& row) const {
  long id = offset_[i];
  for (int j = 0; j < t_; ++j) {
    int v = row[subsets_[i][j]];
    if (v == kUnset) return -1;
    id += v * radix_[i][j];
  }
  return id;
}

size_t CoverageTable::subset_of(long id) const {
  return static_cast<size_t>(std::upper_bound(offset_.begin(), offset_.end(), id) -
                             offset_.begin() - 1);
}

std::vector<int> CoverageTable::values_of(long id) const {
  size_t i = subset_of(id);
  long rest = id - offset_[i];
  std::vector<int> v(t_);
  for (int j = 0; j < t_; ++j) {
    v[j] = static_cast<int>(rest / radix_[i][j]);
    rest %= radix_[i][j];
  }
  return v;
}

void CoverageTable::bump(long id, int delta) {
  uint32_t before = count_[id];
  count_[id] = before + delta;
  if (!required_[id]) return;
  if (before == 0 && delta > 0) {
    --uncovered_;
    if (tracking_) {
      long last = uncovered_list_.back();
      position_[last] = position_[id];
      uncovered_list_[position_[id]] = last;
      uncovered_list_.pop_back();
      position_[id] = -1;
    }
  } else if (count_[id] == 0) {
    ++uncovered_;
    if (tracking_) {
      position_[id] = static_cast<int32_t>(uncovered_list_.size());
      uncovered_list_.push_back(id);
    }
  }
}

void CoverageTable::add_row(const Tuple& row, int delta) {
  for (size_t i = 0; i < subsets_.size(); ++i) {
    long id = index(i, row);
    if (id >= 0) bump(id, delta);
  }
}

void CoverageTable::change_cell(Tuple& row, int c, int new_value) {
  for (int i : by_column_[c]) {
    long id = index(i, row);
    if (id >= 0) bump(id, -1);
  }
  row[c] = new_value;
  for (int i : by_column_[c]) {
    long id = index(i, row);
    if (id >= 0) bump(id, +1);
  }
}

void CoverageTable::track_uncovered() {
  tracking_ = true;
  uncovered_list_.clear();
  position_.assign(count_.size(), -1);
  for (long id = 0; id < total(); ++id)
    if (required_[id] && count_[id] == 0) {
      position_[id] = static_cast<int32_t>(uncovered_list_.size());
      uncovered_list_.push_back(id);
    }
}

}  // namespace tess::design
