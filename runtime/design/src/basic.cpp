// full, diagonal, explicit designs, set algebra, filter and projection.
#include "tess/design/basic.hpp"

#include <map>
#include <set>

namespace tess::design {

namespace {

std::shared_ptr<const Space> share(const Space& s) {
  check_space(s);
  return std::make_shared<const Space>(s);
}

// Depth-first enumeration in lexicographic order, pruning partial tuples that already fail.
void enumerate(const Space& s, Tuple& t, size_t f, std::vector<Tuple>& out, size_t limit) {
  if (s.evaluate(t) == Truth::False) return;
  if (f == t.size()) {
    if (out.size() >= limit)
      throw DesignError("full(" + s.name + ") has more than " + std::to_string(limit) +
                        " tuples; use covering(S, strength: 2) or sample(S, n) instead");
    out.push_back(t);
    return;
  }
  for (int l = 0; l < static_cast<int>(s.factors[f].levels.size()); ++l) {
    t[f] = l;
    enumerate(s, t, f + 1, out, limit);
  }
  t[f] = kUnset;
}

Design same_space_result(const Design& a) {
  Design d;
  d.space = a.space;
  return d;
}

std::set<Tuple> row_set(const Design& d) { return std::set<Tuple>(d.rows.begin(), d.rows.end()); }

// a's rows that are (or are not) in b, in a's order.
Design keep_rows(const Design& a, const Design& b, bool in_b) {
  Design d = same_space_result(a);
  std::set<Tuple> other = row_set(b);
  for (const Tuple& t : a.rows)
    if ((other.count(t) > 0) == in_b) d.rows.push_back(t);
  return d;
}

void remap(Constraint& c, const std::vector<int>& new_index) {
  for (Term* term : {&c.lhs, &c.rhs})
    if (term->kind == Term::Kind::Factor) term->factor = new_index[term->factor];
  for (Term& term : c.set)
    if (term.kind == Term::Kind::Factor) term.factor = new_index[term.factor];
  for (Constraint& k : c.kids) remap(k, new_index);
}

}  // namespace

Design full(const Space& s, size_t limit) {
  Design d;
  d.space = share(s);
  Tuple t(s.factors.size(), kUnset);
  enumerate(s, t, 0, d.rows, limit);
  if (d.rows.empty()) d.notes.push_back("no tuple satisfies every constraint of the space");
  return d;
}

Design diagonal(const Space& s) {
  Design d;
  d.space = share(s);
  size_t n = s.factors[0].levels.size();
  for (const Factor& f : s.factors)
    if (f.levels.size() != n)
      throw DesignError("diagonal needs factors of one size: '" + s.factors[0].name + "' has " +
                        std::to_string(n) + " levels but '" + f.name + "' has " +
                        std::to_string(f.levels.size()) +
                        "; use sample(S, n, cover: \"marginals\") instead");
  int dropped = 0;
  for (size_t l = 0; l < n; ++l) {
    Tuple t(s.factors.size(), static_cast<int>(l));
    if (s.valid(t))
      d.rows.push_back(t);
    else
      ++dropped;
  }
  if (dropped)
    d.notes.push_back(std::to_string(dropped) +
                      " diagonal tuple(s) violate the constraints and were left out");
  return d;
}

Design design(const Space& s, const std::vector<Tuple>& rows) {
  Design d;
  d.space = share(s);
  std::map<Tuple, size_t> seen;
  for (size_t r = 0; r < rows.size(); ++r) {
    const Tuple& t = rows[r];
    std::string which = "row " + std::to_string(r);
    check_row(s, t, which);
    auto [it, fresh] = seen.emplace(t, r);
    if (!fresh)
      throw DesignError(which + " " + s.tuple_text(t) + " repeats row " +
                        std::to_string(it->second) + "; a design holds each tuple once");
    d.rows.push_back(t);
  }
  return d;
}

Design design(const Space& s, const std::vector<std::vector<std::string>>& rows) {
  check_space(s);
  std::vector<Tuple> indexed;
  for (size_t r = 0; r < rows.size(); ++r) {
    if (rows[r].size() != s.factors.size())
      throw DesignError("row " + std::to_string(r) + " has " + std::to_string(rows[r].size()) +
                        " values but the space has " + std::to_string(s.factors.size()) +
                        " factors");
    Tuple t;
    for (size_t f = 0; f < rows[r].size(); ++f) {
      const Factor& factor = s.factors[f];
      int l = factor.find(rows[r][f]);
      if (l < 0) {
        std::vector<std::string> names;
        for (const Level& level : factor.levels) names.push_back(level.name);
        throw DesignError("row " + std::to_string(r) + ": '" + rows[r][f] +
                          "' is not a level of factor '" + factor.name + "'" +
                          did_you_mean(rows[r][f], names));
      }
      t.push_back(l);
    }
    indexed.push_back(t);
  }
  return design(s, indexed);
}

Design unite(const Design& a, const Design& b) {
  check_same_space(a, b, "union");
  Design d = same_space_result(a);
  d.rows = a.rows;
  std::set<Tuple> have = row_set(a);
  for (const Tuple& t : b.rows)
    if (have.insert(t).second) d.rows.push_back(t);
  return d;
}

Design intersect(const Design& a, const Design& b) {
  check_same_space(a, b, "intersection");
  return keep_rows(a, b, true);
}

Design subtract(const Design& a, const Design& b) {
  check_same_space(a, b, "difference");
  return keep_rows(a, b, false);
}

Design filter(const Design& d, const std::function<bool(const Tuple&)>& keep) {
  Design out = same_space_result(d);
  for (const Tuple& t : d.rows)
    if (keep(t)) out.rows.push_back(t);
  return out;
}

Space subspace(const Space& s, const std::vector<int>& keep) {
  Space out;
  out.name = s.name;
  std::vector<int> new_index(s.factors.size(), -1);
  for (size_t i = 0; i < keep.size(); ++i) {
    new_index[keep[i]] = static_cast<int>(i);
    out.factors.push_back(s.factors[keep[i]]);
  }
  for (const Constraint& c : s.constraints) {
    bool inside = true;
    for (int f : Space::factors_of(c)) inside = inside && new_index[f] >= 0;
    if (!inside) continue;
    Constraint copy = c;
    remap(copy, new_index);
    out.constraints.push_back(copy);
  }
  return out;
}

Design project(const Design& d, const std::vector<std::string>& factor_names) {
  const Space& s = *d.space;
  std::vector<std::string> all;
  for (const Factor& f : s.factors) all.push_back(f.name);
  std::vector<int> keep;
  for (const std::string& name : factor_names) {
    int f = s.find_factor(name);
    if (f < 0)
      throw DesignError("project: unknown factor '" + name + "'" + did_you_mean(name, all));
    for (int k : keep)
      if (k == f) throw DesignError("project: factor '" + name + "' is listed twice");
    keep.push_back(f);
  }
  if (keep.empty()) throw DesignError("project: name at least one factor to keep");
  Design out;
  out.space = std::make_shared<const Space>(subspace(s, keep));
  std::set<Tuple> seen;
  for (const Tuple& t : d.rows) {
    Tuple p;
    for (int f : keep) p.push_back(t[f]);
    if (seen.insert(p).second) out.rows.push_back(p);
  }
  if (out.rows.size() < d.rows.size())
    out.notes.push_back(std::to_string(d.rows.size() - out.rows.size()) +
                        " tuple(s) coincide after projection and were merged");
  return out;
}

}  // namespace tess::design
