// Three-valued evaluation of space constraints on full and partial tuples.
#include "tess/design/space.hpp"

#include <algorithm>

namespace tess::design {

int Factor::find(const std::string& level_name) const {
  for (size_t i = 0; i < levels.size(); ++i)
    if (levels[i].name == level_name) return static_cast<int>(i);
  return -1;
}

int Space::find_factor(const std::string& factor_name) const {
  for (size_t i = 0; i < factors.size(); ++i)
    if (factors[i].name == factor_name) return static_cast<int>(i);
  return -1;
}

std::vector<int> Space::factor_sizes() const {
  std::vector<int> sizes;
  for (const Factor& f : factors) sizes.push_back(static_cast<int>(f.levels.size()));
  return sizes;
}

namespace {

// The value a term takes under a tuple: a level (name and optional number), or unknown.
struct Resolved {
  bool known = false;
  const std::string* name = nullptr;
  std::optional<double> number;
};

Resolved resolve(const Term& term, const Space& s, const Tuple& t) {
  Resolved r;
  switch (term.kind) {
    case Term::Kind::Factor: {
      int level = t[term.factor];
      if (level == kUnset) return r;
      const Level& l = s.factors[term.factor].levels[level];
      r.known = true;
      r.name = &l.name;
      r.number = l.number;
      return r;
    }
    case Term::Kind::Level:
      r.known = true;
      r.name = &term.text;
      return r;
    case Term::Kind::Number:
      r.known = true;
      r.name = &term.text;
      r.number = term.number;
      return r;
  }
  return r;
}

bool equal(const Resolved& a, const Resolved& b) {
  if (a.number && b.number) return *a.number == *b.number;
  return *a.name == *b.name;
}

bool compare(CmpOp op, const Resolved& a, const Resolved& b) {
  switch (op) {
    case CmpOp::Eq:
      return equal(a, b);
    case CmpOp::Ne:
      return !equal(a, b);
    default:
      break;
  }
  // Ordering: numbers when both sides are numeric, otherwise level names.
  int order;
  if (a.number && b.number)
    order = *a.number < *b.number ? -1 : (*a.number > *b.number ? 1 : 0);
  else
    order = a.name->compare(*b.name) < 0 ? -1 : (a.name->compare(*b.name) > 0 ? 1 : 0);
  switch (op) {
    case CmpOp::Lt:
      return order < 0;
    case CmpOp::Le:
      return order <= 0;
    case CmpOp::Gt:
      return order > 0;
    case CmpOp::Ge:
      return order >= 0;
    default:
      return false;
  }
}

Truth from_bool(bool b) { return b ? Truth::True : Truth::False; }

void collect(const Constraint& c, std::vector<int>& out) {
  auto add = [&](const Term& term) {
    if (term.kind == Term::Kind::Factor) out.push_back(term.factor);
  };
  add(c.lhs);
  add(c.rhs);
  for (const Term& term : c.set) add(term);
  for (const Constraint& k : c.kids) collect(k, out);
}

}  // namespace

Truth evaluate(const Constraint& c, const Space& s, const Tuple& t) {
  switch (c.kind) {
    case Constraint::Kind::Bool:
      return from_bool(c.value);
    case Constraint::Kind::Compare: {
      Resolved a = resolve(c.lhs, s, t), b = resolve(c.rhs, s, t);
      if (!a.known || !b.known) return Truth::Unknown;
      return from_bool(compare(c.cmp, a, b));
    }
    case Constraint::Kind::In: {
      Resolved a = resolve(c.lhs, s, t);
      if (!a.known) return Truth::Unknown;
      bool unknown = false;
      for (const Term& term : c.set) {
        Resolved b = resolve(term, s, t);
        if (!b.known) {
          unknown = true;
          continue;
        }
        if (equal(a, b)) return Truth::True;
      }
      return unknown ? Truth::Unknown : Truth::False;
    }
    case Constraint::Kind::Not: {
      Truth v = evaluate(c.kids[0], s, t);
      return v == Truth::Unknown ? v : from_bool(v == Truth::False);
    }
    case Constraint::Kind::And: {
      Truth a = evaluate(c.kids[0], s, t);
      if (a == Truth::False) return a;
      Truth b = evaluate(c.kids[1], s, t);
      if (b == Truth::False) return b;
      return (a == Truth::True && b == Truth::True) ? Truth::True : Truth::Unknown;
    }
    case Constraint::Kind::Or: {
      Truth a = evaluate(c.kids[0], s, t);
      if (a == Truth::True) return a;
      Truth b = evaluate(c.kids[1], s, t);
      if (b == Truth::True) return b;
      return (a == Truth::False && b == Truth::False) ? Truth::False : Truth::Unknown;
    }
    case Constraint::Kind::Implies: {
      Truth a = evaluate(c.kids[0], s, t);
      if (a == Truth::False) return Truth::True;
      Truth b = evaluate(c.kids[1], s, t);
      if (b == Truth::True) return Truth::True;
      return (a == Truth::True && b == Truth::False) ? Truth::False : Truth::Unknown;
    }
  }
  return Truth::Unknown;
}

Truth Space::evaluate(const Tuple& t) const {
  Truth all = Truth::True;
  for (const Constraint& c : constraints) {
    Truth v = design::evaluate(c, *this, t);
    if (v == Truth::False) return v;
    if (v == Truth::Unknown) all = Truth::Unknown;
  }
  return all;
}

std::vector<int> Space::factors_of(const Constraint& c) {
  std::vector<int> out;
  collect(c, out);
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

std::string Space::tuple_text(const Tuple& t) const {
  std::string out = "(";
  for (size_t i = 0; i < t.size(); ++i) {
    if (i) out += ", ";
    out += t[i] == kUnset ? "*" : factors[i].levels[t[i]].name;
  }
  return out + ")";
}

}  // namespace tess::design
