// Covering-array sizes against the best known sizes (Colbourn's tables; for CA(2,q+2,q) the
// q^2+q-1 construction) and Microsoft PICT's default output, with the time per case on one
// core. "srch" rows force IPOG + annealing where an algebraic array would apply.
// Usage: design_bench [seconds of improvement per case]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "tess/design/covering.hpp"

using namespace tess::design;

namespace {

struct Case {
  int t, k, v;
  bool search;  // force IPOG + annealing even where an algebraic array exists
  int best;     // best known size, 0 when we do not quote one
  int pict;     // PICT's default size, 0 when not measured
};

Space uniform(int k, int v) {
  Space s;
  s.name = std::to_string(v) + "^" + std::to_string(k);
  for (int f = 0; f < k; ++f) {
    Factor factor;
    factor.name = std::string("f").append(std::to_string(f));
    for (int l = 0; l < v; ++l)
      factor.levels.push_back({std::to_string(l), static_cast<double>(l)});
    s.factors.push_back(factor);
  }
  return s;
}

// Levels given as {count, levels} runs, e.g. {{1, 5}, {8, 3}, {2, 2}} = 5^1 3^8 2^2.
Space mixed(const std::vector<std::pair<int, int>>& runs) {
  Space s;
  for (auto [count, levels] : runs)
    for (int i = 0; i < count; ++i) {
      Space one = uniform(1, levels);
      one.factors[0].name = std::string("f").append(std::to_string(s.factors.size()));
      s.factors.push_back(one.factors[0]);
    }
  return s;
}

// The two-stage space of the paper's Q3 (o1, c1, o2, c2; o1 != o2, c1 != c2), written out.
Space two_stage() {
  Space s = mixed({{1, 4}, {1, 3}, {1, 4}, {1, 3}});
  const char* names[] = {"o1", "c1", "o2", "c2"};
  for (int f = 0; f < 4; ++f) s.factors[f].name = names[f];
  for (auto [f, g] : {std::pair{0, 2}, std::pair{1, 3}}) {
    Constraint c;
    c.kind = Constraint::Kind::Compare;
    c.cmp = CmpOp::Ne;
    c.lhs.kind = c.rhs.kind = Term::Kind::Factor;
    c.lhs.factor = f;
    c.rhs.factor = g;
    c.source = std::string(names[f]).append(" != ").append(names[g]);
    s.constraints.push_back(c);
  }
  return s;
}

// Mixed-level and constrained spaces: size against the trivial lower bound (the product of
// the t largest level counts; for the constrained space, the valid (o1, o2) pairs).
void mixed_cases(double seconds) {
  struct Mixed {
    const char* name;
    Space space;
    int t;
    size_t lower;
  };
  const std::vector<Mixed> cases = {
      {"5^1 3^8 2^2", mixed({{1, 5}, {8, 3}, {2, 2}}), 2, 15},
      {"4^5 3^4", mixed({{5, 4}, {4, 3}}), 2, 16},
      {"6 5 4^6 3^8 2^3", mixed({{1, 6}, {1, 5}, {6, 4}, {8, 3}, {3, 2}}), 2, 30},
      {"4^15 3^17 2^29", mixed({{15, 4}, {17, 3}, {29, 2}}), 2, 16},
      {"4^4 3^3 t3", mixed({{4, 4}, {3, 3}}), 3, 64},
      {"two-stage Q3", two_stage(), 2, 12},
  };
  std::printf("\n%-18s %6s %6s %9s  %s\n", "mixed case", "size", "lower", "seconds", "method");
  for (const Mixed& c : cases) {
    CoveringOptions o;
    o.strength = c.t;
    o.time_limit = seconds;
    auto start = std::chrono::steady_clock::now();
    CoveringResult r = covering_report(c.space, o);
    double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("%-18s %6zu %6zu %9.3f  %s%s\n", c.name, r.design.size(), c.lower, took,
                r.method.c_str(), r.time_bound_hit ? " (time bound hit)" : "");
    std::fflush(stdout);
  }
}

}  // namespace

int main(int argc, char** argv) {
  double seconds = argc > 1 ? std::atof(argv[1]) : 1.5;
  const std::vector<Case> cases = {
      {2, 5, 4, false, 16, 20}, {2, 10, 2, false, 6, 8},  {3, 5, 4, false, 64, 96},
      {2, 4, 3, false, 9, 12},  // the four
      {2, 4, 2, false, 5, 0},   {2, 20, 2, false, 8, 0},  {2, 5, 3, false, 11, 0},
      {2, 6, 3, false, 12, 0},  {2, 7, 3, false, 12, 0},  {2, 6, 4, false, 19, 0},
      {2, 6, 5, false, 25, 0},  {2, 8, 7, false, 49, 0},  {3, 5, 2, false, 10, 0},
      {3, 6, 2, false, 12, 0},  {3, 11, 2, false, 12, 0}, {3, 6, 4, false, 64, 0},
      {4, 5, 2, false, 16, 0},  {2, 20, 3, false, 0, 0},  {2, 10, 5, false, 0, 0},
      {3, 8, 3, false, 0, 0},   {2, 7, 5, false, 29, 0},  {2, 9, 7, false, 55, 0},
      {2, 10, 4, false, 0, 0},  {2, 15, 7, false, 0, 0},  {4, 8, 2, false, 0, 0},
      {2, 5, 4, true, 16, 0},   {2, 10, 2, true, 6, 0},   {3, 5, 4, true, 64, 0},
      {2, 4, 3, true, 9, 0},    {3, 6, 4, true, 64, 0},   {2, 20, 2, true, 8, 0},
  };
  std::printf("%-16s %6s %6s %6s %7s %9s  %s\n", "case", "size", "best", "pict", "ratio", "seconds",
              "method");
  double worst = 0;
  for (const Case& c : cases) {
    CoveringOptions o;
    o.strength = c.t;
    o.time_limit = seconds;
    o.constructions = !c.search;
    auto start = std::chrono::steady_clock::now();
    CoveringResult r = covering_report(uniform(c.k, c.v), o);
    double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    char name[32];
    std::snprintf(name, sizeof name, "CA(%d,%d,%d)%s", c.t, c.k, c.v, c.search ? " srch" : "");
    std::string best = c.best ? std::to_string(c.best) : "-";
    std::string pict = c.pict ? std::to_string(c.pict) : "-";
    std::string ratio = "-";
    if (c.best) {
      double q = static_cast<double>(r.design.size()) / c.best;
      if (q > worst) worst = q;
      char buf[16];
      std::snprintf(buf, sizeof buf, "%.3f", q);
      ratio = buf;
    }
    std::printf("%-16s %6zu %6s %6s %7s %9.3f  %s%s\n", name, r.design.size(), best.c_str(),
                pict.c_str(), ratio.c_str(), took, r.method.c_str(),
                r.time_bound_hit ? " (time bound hit)" : "");
    std::fflush(stdout);
  }
  std::printf("worst size / best known: %.3f\n", worst);
  mixed_cases(seconds);
  return 0;
}
