// Seen-pair coverage and the exact shift terms of Proposition 1 between two designs.
#include "tess/design/diagnosis.hpp"

#include <cmath>
#include <map>
#include <set>

#include "tess/design/combinations.hpp"

namespace tess::design {

namespace {

std::vector<int> pick(const Tuple& t, const std::vector<int>& columns) {
  std::vector<int> v;
  for (int c : columns) v.push_back(t[c]);
  return v;
}

Tuple without(const Tuple& t, int factor) {
  Tuple rest;
  for (size_t f = 0; f < t.size(); ++f)
    if (static_cast<int>(f) != factor) rest.push_back(t[f]);
  return rest;
}

void require_rows(const Design& d, const std::string& what, const std::string& role) {
  if (d.rows.empty())
    throw DesignError(what + ": the " + role +
                      " design is empty, so its distribution is undefined");
}

}  // namespace

CoverageReport coverage(const Design& train, const Design& test, int strength) {
  check_same_space(train, test, "coverage");
  int k = static_cast<int>(train.space->factors.size());
  if (strength < 1 || strength > k)
    throw DesignError("coverage: strength must be between 1 and the number of factors (" +
                      std::to_string(k) + "), got " + std::to_string(strength));
  CoverageReport r;
  r.space = test.space;
  r.strength = strength;
  r.subsets = combinations(k, strength);
  std::vector<std::set<std::vector<int>>> train_seen(r.subsets.size()), test_seen(r.subsets.size());
  for (size_t i = 0; i < r.subsets.size(); ++i)
    for (const Tuple& t : train.rows) train_seen[i].insert(pick(t, r.subsets[i]));
  std::set<Tuple> train_rows(train.rows.begin(), train.rows.end());
  r.totals.resize(r.subsets.size());
  r.histogram.assign(r.subsets.size() + 1, 0);
  for (const Tuple& t : test.rows) {
    TupleCoverage row;
    row.tuple = t;
    row.in_train = train_rows.count(t) > 0;
    for (size_t i = 0; i < r.subsets.size(); ++i) {
      std::vector<int> v = pick(t, r.subsets[i]);
      bool seen = train_seen[i].count(v) > 0;
      row.seen_each.push_back(seen);
      row.seen += seen;
      r.totals[i].test_rows_seen += seen;
      if (test_seen[i].insert(v).second) {
        ++r.totals[i].test_tuples;
        r.totals[i].seen += seen;
      }
    }
    ++r.histogram[row.seen];
    r.rows.push_back(row);
  }
  for (size_t i = 0; i < r.subsets.size(); ++i) r.totals[i].factors = r.subsets[i];
  return r;
}

ShiftReport shift(const Design& train, const Design& test) {
  check_same_space(train, test, "shift");
  require_rows(train, "shift", "training");
  require_rows(test, "shift", "test");
  const Space& s = *train.space;
  ShiftReport r;
  r.space = train.space;
  double np = static_cast<double>(train.size()), nq = static_cast<double>(test.size());
  for (size_t i = 0; i < s.factors.size(); ++i) {
    int f = static_cast<int>(i);
    FactorShift fs;
    fs.factor = f;
    fs.name = s.factors[i].name;
    // Per level of factor i: the rest of each tuple, for p (train) and q (test).
    std::map<int, std::vector<Tuple>> p_rest, q_rest;
    for (const Tuple& t : train.rows) p_rest[t[i]].push_back(without(t, f));
    for (const Tuple& t : test.rows) q_rest[t[i]].push_back(without(t, f));
    for (int l = 0; l < static_cast<int>(s.factors[i].levels.size()); ++l) {
      double pl = p_rest.count(l) ? p_rest[l].size() / np : 0.0;
      double ql = q_rest.count(l) ? q_rest[l].size() / nq : 0.0;
      fs.marginal += std::fabs(ql - pl);
      if (pl == 0) continue;
      if (ql == 0) {
        ++fs.unsupported;
        continue;
      }
      // Designs hold distinct tuples, so each conditional is uniform over its rests.
      double wp = 1.0 / p_rest[l].size(), wq = 1.0 / q_rest[l].size();
      std::set<Tuple> in_p(p_rest[l].begin(), p_rest[l].end()),
          in_q(q_rest[l].begin(), q_rest[l].end());
      double distance = 0;
      for (const Tuple& rest : in_p) distance += in_q.count(rest) ? std::fabs(wq - wp) : wp;
      for (const Tuple& rest : in_q)
        if (!in_p.count(rest)) distance += wq;
      fs.compositional += pl * distance;
    }
    r.factors.push_back(fs);
  }
  return r;
}

}  // namespace tess::design
