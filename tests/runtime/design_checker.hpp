// An independent checker for designs in the tests: brute force over the space's tuples, sharing
// nothing with the generators' bookkeeping (only Space::valid, the constraint contract).
#pragma once

#include <gtest/gtest.h>

#include <functional>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "tess/design/design.hpp"

namespace tess::design::testing {

// Calls visit on every t-subset of {0..k-1} (columns ascending).
inline void each_subset(int k, int t, const std::function<void(const std::vector<int>&)>& visit) {
  std::vector<int> cols;
  std::function<void(int)> rec = [&](int from) {
    if (static_cast<int>(cols.size()) == t) {
      visit(cols);
      return;
    }
    for (int c = from; c < k; ++c) {
      cols.push_back(c);
      rec(c + 1);
      cols.pop_back();
    }
  };
  rec(0);
}

inline std::vector<int> pick(const Tuple& row, const std::vector<int>& cols) {
  std::vector<int> v;
  for (int c : cols) v.push_back(row[c]);
  return v;
}

// Every valid full tuple, by plain odometer enumeration (small spaces only).
inline std::vector<Tuple> all_valid(const Space& s) {
  std::vector<Tuple> out;
  Tuple t(s.factors.size(), 0);
  while (true) {
    if (s.valid(t)) out.push_back(t);
    size_t f = 0;
    while (f < t.size() && ++t[f] == static_cast<int>(s.factors[f].levels.size())) t[f++] = 0;
    if (f == t.size()) break;
  }
  return out;
}

// Rows are full, in range, valid and distinct.
inline ::testing::AssertionResult rows_ok(const Design& d) {
  const Space& s = *d.space;
  std::set<Tuple> seen;
  for (const Tuple& row : d.rows) {
    if (row.size() != s.factors.size())
      return ::testing::AssertionFailure() << "row of wrong width";
    for (size_t f = 0; f < row.size(); ++f)
      if (row[f] < 0 || row[f] >= static_cast<int>(s.factors[f].levels.size()))
        return ::testing::AssertionFailure() << "level out of range in " << s.tuple_text(row);
    if (!s.valid(row)) return ::testing::AssertionFailure() << "invalid row " << s.tuple_text(row);
    if (!seen.insert(row).second)
      return ::testing::AssertionFailure() << "repeated row " << s.tuple_text(row);
  }
  return ::testing::AssertionSuccess();
}

// Every t-tuple some valid tuple contains appears in a row. With `brute` the required set comes
// from enumerating the space; otherwise (unconstrained spaces) every t-tuple is required.
inline ::testing::AssertionResult covers(const Design& d, int t, bool brute,
                                         long* required_out = nullptr) {
  ::testing::AssertionResult ok = rows_ok(d);
  if (!ok) return ok;
  const Space& s = *d.space;
  int k = static_cast<int>(s.factors.size());
  std::vector<Tuple> valid;
  if (brute) valid = all_valid(s);
  long required = 0;
  std::string missing;
  each_subset(k, t, [&](const std::vector<int>& cols) {
    std::set<std::vector<int>> have, need;
    for (const Tuple& row : d.rows) have.insert(pick(row, cols));
    if (brute) {
      for (const Tuple& row : valid) need.insert(pick(row, cols));
    } else {
      std::vector<int> v(t, 0);
      while (true) {
        need.insert(v);
        int j = 0;
        while (j < t && ++v[j] == static_cast<int>(s.factors[cols[j]].levels.size())) v[j++] = 0;
        if (j == t) break;
      }
    }
    required += static_cast<long>(need.size());
    for (const auto& v : need)
      if (!have.count(v) && missing.empty()) {
        missing = "columns";
        for (size_t j = 0; j < cols.size(); ++j)
          missing += " " + s.factors[cols[j]].name + "=" + std::to_string(v[j]);
      }
  });
  if (required_out) *required_out = required;
  if (!missing.empty()) return ::testing::AssertionFailure() << "uncovered t-tuple: " << missing;
  return ::testing::AssertionSuccess();
}

// Every t-tuple of levels of every t factors appears; with `exact`, equally often.
inline ::testing::AssertionResult orthogonal_ok(const Design& d, int t, bool exact) {
  ::testing::AssertionResult ok = covers(d, t, false);
  if (!ok || !exact) return ok;
  const Space& s = *d.space;
  std::string problem;
  each_subset(static_cast<int>(s.factors.size()), t, [&](const std::vector<int>& cols) {
    std::map<std::vector<int>, int> n;
    for (const Tuple& row : d.rows) ++n[pick(row, cols)];
    long cells = 1;
    for (int c : cols) cells *= static_cast<long>(s.factors[c].levels.size());
    if (static_cast<long>(d.rows.size()) % cells)
      problem = "row count not a multiple of the cell count";
    for (const auto& [v, count] : n)
      if (count != static_cast<long>(d.rows.size()) / cells && problem.empty())
        problem = "unbalanced cell on factors " + s.factors[cols[0]].name + "...";
  });
  if (!problem.empty()) return ::testing::AssertionFailure() << problem;
  return ::testing::AssertionSuccess();
}

}  // namespace tess::design::testing
