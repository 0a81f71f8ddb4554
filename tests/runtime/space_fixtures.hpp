// Spaces the design tests share: uniform grids, the paper's task spaces, random constrained ones.
#pragma once

#include <string>
#include <vector>

#include "tess/design/rng.hpp"
#include "tess/design/space.hpp"

namespace tess::design::testing {

// "f3" and the like; append() sidesteps a GCC 12 -Wrestrict false positive on "lit" + string.
inline std::string numbered(const std::string& prefix, long n) {
  return std::string(prefix).append(std::to_string(n));
}

inline Factor make_factor(const std::string& name, int levels, const std::string& prefix = "") {
  Factor f;
  f.name = name;
  for (int l = 0; l < levels; ++l)
    f.levels.push_back({numbered(prefix.empty() ? name : prefix, l), std::nullopt});
  return f;
}

inline Factor named_factor(const std::string& name, const std::vector<std::string>& levels) {
  Factor f;
  f.name = name;
  for (const auto& l : levels) f.levels.push_back({l, std::nullopt});
  return f;
}

inline Space grid(const std::vector<int>& sizes) {
  Space s{std::string(1, 'G'), {}, {}};  // not `s.name = "G"`: GCC 12 warns falsely (-Wrestrict)
  for (size_t i = 0; i < sizes.size(); ++i)
    s.factors.push_back(make_factor(numbered("f", static_cast<long>(i)), sizes[i]));
  return s;
}

inline Term factor_term(int f) {
  Term t;
  t.kind = Term::Kind::Factor;
  t.factor = f;
  return t;
}

inline Term level_term(const std::string& name) {
  Term t;
  t.kind = Term::Kind::Level;
  t.text = name;
  return t;
}

inline Constraint compare(const Term& a, CmpOp op, const Term& b, const std::string& source) {
  Constraint c;
  c.kind = Constraint::Kind::Compare;
  c.cmp = op;
  c.lhs = a;
  c.rhs = b;
  c.source = source;
  return c;
}

inline Constraint implies(const Constraint& a, const Constraint& b, const std::string& source) {
  Constraint c;
  c.kind = Constraint::Kind::Implies;
  c.kids = {a, b};
  c.source = source;
  return c;
}

// The two factors differ, written on level names (so factors need shared level names).
inline Constraint differ(const Space& s, int f, int g) {
  return compare(factor_term(f), CmpOp::Ne, factor_term(g),
                 s.factors[f].name + " != " + s.factors[g].name);
}

// The paper's pick-place-press space, 4 x 4 x 4.
inline Space ppp() {
  Space s;
  s.name = "PPP";
  s.factors = {named_factor("obj", {"cross", "cube", "cylinder", "milk"}),
               named_factor("cont", {"bin", "mug", "plate", "mug_nh"}),
               named_factor("button", {"red", "green", "blue", "yellow"})};
  return s;
}

// The dependent two-stage space: o1 != o2, c1 != c2.
inline Space two_stage(int objects = 4, int receptacles = 3) {
  Space s;
  s.name = "TwoStage";
  s.factors = {make_factor("o1", objects, "obj"), make_factor("c1", receptacles, "rec"),
               make_factor("o2", objects, "obj"), make_factor("c2", receptacles, "rec")};
  s.constraints = {differ(s, 0, 2), differ(s, 1, 3)};
  return s;
}

// Levels 2-7, `k` factors, a few random != and implication constraints on shared level names.
inline Space random_space(Rng& rng, int k, int max_constraints) {
  Space s;
  s.name = "R";
  for (int f = 0; f < k; ++f)
    s.factors.push_back(make_factor(numbered("f", f), 2 + static_cast<int>(rng.below(6)), "v"));
  int n = static_cast<int>(rng.below(max_constraints + 1));
  for (int c = 0; c < n; ++c) {
    int f = static_cast<int>(rng.below(k)), g = static_cast<int>(rng.below(k));
    if (f == g) continue;
    if (rng.below(2) == 0) {
      s.constraints.push_back(differ(s, f, g));
    } else {
      std::string a = numbered("v", static_cast<long>(rng.below(s.factors[f].levels.size())));
      std::string b = numbered("v", static_cast<long>(rng.below(s.factors[g].levels.size())));
      Constraint lhs =
          compare(factor_term(f), CmpOp::Eq, level_term(a), s.factors[f].name + " == " + a);
      Constraint rhs =
          compare(factor_term(g), CmpOp::Ne, level_term(b), s.factors[g].name + " != " + b);
      s.constraints.push_back(implies(lhs, rhs, lhs.source + " => " + rhs.source));
    }
  }
  return s;
}

}  // namespace tess::design::testing
