// The orthogonal-array constructions and the choice among them for a given space.
#include "tess/design/orthogonal.hpp"

#include <algorithm>
#include <set>

#include "tess/design/basic.hpp"
#include "tess/design/galois.hpp"

namespace tess::design {

namespace {

long power(long base, int e) {
  long r = 1;
  while (e-- > 0) r *= base;
  return r;
}

// Every vector of GF(q)^n (or Z_v^n), first coordinate most significant.
std::vector<std::vector<int>> all_vectors(int q, int n) {
  std::vector<std::vector<int>> out;
  long count = power(q, n);
  for (long code = 0; code < count; ++code) {
    std::vector<int> x(n);
    long c = code;
    for (int j = n - 1; j >= 0; --j, c /= q) x[j] = static_cast<int>(c % q);
    out.push_back(x);
  }
  return out;
}

std::string levels_text(const Space& s) {
  std::string out;
  for (size_t f = 0; f < s.factors.size(); ++f)
    out += (f ? " x " : "") + std::to_string(s.factors[f].levels.size());
  return out;
}

std::string no_array(const Space& s, int t, const std::string& why) {
  return "no orthogonal array of strength " + std::to_string(t) + " for levels " + levels_text(s) +
         ": " + why + "; use covering(S, strength: " + std::to_string(t) + ")";
}

}  // namespace

Array rao_hamming(int q, int n) {
  GaloisField gf(q);
  // Projective points: nonzero vectors whose first nonzero coordinate is 1; unit vectors first
  // so the first n columns reproduce the row index and rows stay distinct.
  std::vector<std::vector<int>> points;
  for (int j = 0; j < n; ++j) {
    std::vector<int> e(n, 0);
    e[j] = 1;
    points.push_back(e);
  }
  for (const auto& x : all_vectors(q, n)) {
    int first = 0;
    while (first < n && x[first] == 0) ++first;
    if (first == n || x[first] != 1) continue;
    if (std::count(x.begin(), x.end(), 0) == n - 1) continue;  // a unit vector, already in
    points.push_back(x);
  }
  Array rows;
  for (const auto& x : all_vectors(q, n)) {
    std::vector<int> row;
    for (const auto& c : points) {
      int dot = 0;
      for (int j = 0; j < n; ++j) dot = gf.add(dot, gf.mul(x[j], c[j]));
      row.push_back(dot);
    }
    rows.push_back(row);
  }
  return rows;
}

Array bush(int q, int t) {
  GaloisField gf(q);
  if (t > q)
    throw DesignError("Bush's construction needs strength <= q (strength " + std::to_string(t) +
                      ", q " + std::to_string(q) + ")");
  Array rows;
  for (const auto& coef : all_vectors(q, t)) {  // coef[0] is the leading coefficient
    std::vector<int> row;
    for (int x = 0; x < q; ++x) {
      int value = 0;  // Horner's rule from the leading coefficient down
      for (int j = 0; j < t; ++j) value = gf.add(gf.mul(value, x), coef[j]);
      row.push_back(value);
    }
    row.push_back(coef[0]);
    if (t == 3 && q % 2 == 0) row.push_back(coef[1]);  // the hyperoval's second point at infinity
    rows.push_back(row);
  }
  return rows;
}

size_t bush_columns(int q, int t) { return q + 1 + (t == 3 && q % 2 == 0 ? 1 : 0); }

Array zero_sum(int v, int t) {
  Array rows;
  for (auto x : all_vectors(v, t)) {
    int sum = 0;
    for (int a : x) sum = (sum + a) % v;
    x.push_back(sum);
    rows.push_back(x);
  }
  return rows;
}

Design orthogonal(const Space& s, int t, int min_symbols) {
  check_space(s);
  int k = static_cast<int>(s.factors.size());
  if (t < 1)
    throw DesignError("orthogonal: strength must be at least 1 (got " + std::to_string(t) + ")");
  if (t > k)
    throw DesignError("orthogonal: strength " + std::to_string(t) + " needs at least " +
                      std::to_string(t) + " factors but the space has " + std::to_string(k) +
                      "; use full(S)");
  std::vector<int> sizes = s.factor_sizes();
  int vmax = *std::max_element(sizes.begin(), sizes.end());
  if (t == k) {
    Design d = full(s);
    long all = 1;
    for (int v : sizes) all *= v;
    if (static_cast<long>(d.size()) != all)
      throw DesignError(no_array(s, t, "the constraints remove tuples the full factorial needs"));
    d.notes.push_back(
        "strength equals the number of factors: the orthogonal array is the full factorial");
    return d;
  }

  // Candidate base arrays with at least k columns; keep the one with the fewest rows.
  Array base;
  int symbols = 0;
  std::string why;
  if (t == 1) {
    for (int r = 0; r < vmax; ++r) base.push_back(std::vector<int>(k, r));
    symbols = vmax;
  } else {
    int q = GaloisField::next_prime_power(std::max(vmax, min_symbols));
    if (t == 2) {
      int n = 2;
      while ((power(q, n) - 1) / (q - 1) < k) ++n;
      if (power(q, n) > 1'000'000)
        why = "the Rao-Hamming array over GF(" + std::to_string(q) + ") would need " +
              std::to_string(power(q, n)) + " rows";
      else
        base = rao_hamming(q, n), symbols = q;
    } else if (t > q) {
      why = "Bush's construction over GF(" + std::to_string(q) + ") reaches strength at most " +
            std::to_string(q);
    } else if (k > static_cast<int>(bush_columns(q, t))) {
      why = "Bush's construction over GF(" + std::to_string(q) + ") gives at most " +
            std::to_string(bush_columns(q, t)) + " factors";
    } else {
      base = bush(q, t), symbols = q;
    }
    if (k == t + 1 && (base.empty() || power(vmax, t) < static_cast<long>(base.size())))
      base = zero_sum(vmax, t), symbols = vmax;
  }
  if (base.empty()) throw DesignError(no_array(s, t, why));

  // Collapse each factor's symbols onto its levels; exact balance survives when v divides q.
  Design d;
  d.space = std::make_shared<const Space>(s);
  std::set<Tuple> seen;
  int repeats = 0;
  for (const auto& row : base) {
    Tuple tuple(k);
    for (int f = 0; f < k; ++f) tuple[f] = row[f] % sizes[f];
    if (!seen.insert(tuple).second) {
      ++repeats;
      continue;
    }
    if (const Constraint* c = violated_constraint(s, tuple))
      throw DesignError(no_array(s, t,
                                 "the array contains " + s.tuple_text(tuple) +
                                     ", which violates constraint '" + c->source +
                                     "' (an orthogonal array holds every level combination)"));
    d.rows.push_back(tuple);
  }
  std::sort(d.rows.begin(), d.rows.end());
  std::string base_name = "OA(" + std::to_string(base.size()) + ", " +
                          std::to_string(base[0].size()) + ", " + std::to_string(symbols) + ", " +
                          std::to_string(t) + ")";
  std::vector<std::string> collapsed, unbalanced;
  for (int f = 0; f < k; ++f) {
    if (sizes[f] == symbols) continue;
    collapsed.push_back(s.factors[f].name);
    if (symbols % sizes[f]) unbalanced.push_back(s.factors[f].name);
  }
  if (!collapsed.empty()) {
    std::string list;
    for (const auto& n : collapsed) list += (list.empty() ? "'" : ", '") + n + "'";
    d.notes.push_back("levels of " + list + " collapsed from " + std::to_string(symbols) +
                      " symbols of " + base_name);
  }
  if (!unbalanced.empty() || repeats)
    d.notes.push_back(
        "exact balance lost: every " + std::to_string(t) +
        "-tuple of levels appears, but not equally often" +
        (repeats ? " (" + std::to_string(repeats) + " repeated rows merged)" : std::string()));
  return d;
}

}  // namespace tess::design
