// Checks shared by every design function: well-formed spaces, same-space operands, validity.
#include "tess/design/design.hpp"

#include <algorithm>
#include <set>

namespace tess::design {

const Tuple& Design::at(long index) const {
  long n = static_cast<long>(rows.size());
  long i = index < 0 ? index + n : index;
  if (i < 0 || i >= n)
    throw DesignError("design index " + std::to_string(index) +
                      " is out of range (the design has " + std::to_string(n) + " tuples)");
  return rows[i];
}

bool Design::contains(const Tuple& t) const {
  return std::find(rows.begin(), rows.end(), t) != rows.end();
}

void check_space(const Space& s) {
  std::string where = s.name.empty() ? "the space" : "space '" + s.name + "'";
  if (s.factors.empty()) throw DesignError(where + " has no factors; declare at least one");
  std::set<std::string> names;
  for (const Factor& f : s.factors) {
    if (!names.insert(f.name).second)
      throw DesignError(where + " declares factor '" + f.name + "' twice");
    if (f.levels.empty())
      throw DesignError("factor '" + f.name + "' of " + where + " has no levels");
    std::set<std::string> levels;
    for (const Level& l : f.levels)
      if (!levels.insert(l.name).second)
        throw DesignError("factor '" + f.name + "' lists level '" + l.name + "' twice");
  }
}

void check_same_space(const Design& a, const Design& b, const std::string& what) {
  const Space& x = *a.space;
  const Space& y = *b.space;
  if (x.factors.size() != y.factors.size())
    throw DesignError(what + ": the designs have " + std::to_string(x.factors.size()) + " and " +
                      std::to_string(y.factors.size()) +
                      " factors; project them onto the same factors first");
  for (size_t f = 0; f < x.factors.size(); ++f) {
    const Factor& fx = x.factors[f];
    const Factor& fy = y.factors[f];
    if (fx.name != fy.name)
      throw DesignError(what + ": factor " + std::to_string(f + 1) + " is '" + fx.name +
                        "' in one design and '" + fy.name + "' in the other");
    bool same = fx.levels.size() == fy.levels.size();
    for (size_t l = 0; same && l < fx.levels.size(); ++l)
      same = fx.levels[l].name == fy.levels[l].name;
    if (!same)
      throw DesignError(what + ": factor '" + fx.name +
                        "' has different levels in the two designs");
  }
}

const Constraint* violated_constraint(const Space& s, const Tuple& t) {
  for (const Constraint& c : s.constraints)
    if (evaluate(c, s, t) == Truth::False) return &c;
  return nullptr;
}

void check_row(const Space& s, const Tuple& t, const std::string& which) {
  if (t.size() != s.factors.size())
    throw DesignError(which + " has " + std::to_string(t.size()) + " values but the space has " +
                      std::to_string(s.factors.size()) + " factors");
  for (size_t f = 0; f < t.size(); ++f)
    if (t[f] < 0 || t[f] >= static_cast<int>(s.factors[f].levels.size()))
      throw DesignError(which + ": level index " + std::to_string(t[f]) + " of factor '" +
                        s.factors[f].name + "' is out of range (it has " +
                        std::to_string(s.factors[f].levels.size()) + " levels)");
  if (const Constraint* c = violated_constraint(s, t))
    throw DesignError(which + " " + s.tuple_text(t) + " violates constraint '" + c->source + "'");
}

namespace {

bool extend(const Space& s, Tuple& t) {
  Truth v = s.evaluate(t);
  if (v == Truth::False) return false;
  if (v == Truth::True) return true;
  // Unknown: some unset factor decides it; branch on the first one a constraint reads.
  for (const Constraint& c : s.constraints) {
    if (evaluate(c, s, t) != Truth::Unknown) continue;
    for (int f : Space::factors_of(c)) {
      if (t[f] != kUnset) continue;
      for (int l = 0; l < static_cast<int>(s.factors[f].levels.size()); ++l) {
        t[f] = l;
        if (extend(s, t)) {
          t[f] = kUnset;
          return true;
        }
      }
      t[f] = kUnset;
      return false;
    }
  }
  return false;
}

}  // namespace

bool extendable(const Space& s, Tuple partial) {
  if (s.constraints.empty()) return true;
  return extend(s, partial);
}

}  // namespace tess::design
