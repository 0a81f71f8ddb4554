// GF(p^m) arithmetic tables; the primitive polynomial is the first one (in coefficient order)
// whose root generates the multiplicative group, which also proves it irreducible.
#include "tess/design/galois.hpp"

#include <string>

#include "tess/design/error.hpp"

namespace tess::design {

namespace {

// Element <-> coefficient vector of length m in base p.
std::vector<int> digits(int a, int p, int m) {
  std::vector<int> d(m);
  for (int j = 0; j < m; ++j, a /= p) d[j] = a % p;
  return d;
}

int number(const std::vector<int>& d, int p) {
  int a = 0;
  for (int j = static_cast<int>(d.size()) - 1; j >= 0; --j) a = a * p + d[j];
  return a;
}

// a * x modulo the monic polynomial x^m + c_{m-1} x^{m-1} + ... + c_0 (x^m = -sum c_j x^j).
int times_x(int a, const std::vector<int>& c, int p) {
  int m = static_cast<int>(c.size());
  std::vector<int> d = digits(a, p, m);
  int top = d[m - 1];
  for (int j = m - 1; j > 0; --j) d[j] = d[j - 1];
  d[0] = 0;
  for (int j = 0; j < m; ++j) d[j] = ((d[j] - top * c[j]) % p + p) % p;
  return number(d, p);
}

}  // namespace

bool GaloisField::is_prime_power(int q, int* p_out, int* m_out) {
  if (q < 2) return false;
  int p = 2;
  while (q % p) ++p;
  int m = 0, rest = q;
  while (rest % p == 0) rest /= p, ++m;
  if (rest != 1) return false;
  if (p_out) *p_out = p;
  if (m_out) *m_out = m;
  return true;
}

int GaloisField::next_prime_power(int n) {
  int q = n < 2 ? 2 : n;
  while (!is_prime_power(q)) ++q;
  return q;
}

GaloisField::GaloisField(int q) : q_(q) {
  if (q > 256 || !is_prime_power(q, &p_, &m_))
    throw DesignError("GF(" + std::to_string(q) +
                      ") does not exist here: the order must be a prime power from 2 to 256");
  add_.resize(q * q);
  for (int a = 0; a < q; ++a)
    for (int b = 0; b < q; ++b) {
      std::vector<int> x = digits(a, p_, m_), y = digits(b, p_, m_);
      for (int j = 0; j < m_; ++j) x[j] = (x[j] + y[j]) % p_;
      add_[a * q + b] = number(x, p_);
    }
  neg_.resize(q);
  for (int a = 0; a < q; ++a)
    for (int b = 0; b < q; ++b)
      if (add_[a * q + b] == 0) neg_[a] = b;
  // Search monic polynomials of degree m by their low coefficients; keep the first primitive one.
  std::vector<int> exp_table;
  for (int code = 1; code < q; ++code) {
    std::vector<int> c = digits(code, p_, m_);
    if (c[0] == 0) continue;
    std::vector<int> powers;
    int e = 1;
    bool ok = true;
    for (int k = 0; k < q - 1; ++k) {
      if (k > 0 && e == 1) {
        ok = false;
        break;
      }
      powers.push_back(e);
      e = times_x(e, c, p_);
    }
    if (ok && e == 1) {
      modulus_ = c;
      exp_table = powers;
      break;
    }
  }
  std::vector<int> log_table(q, 0);
  for (int k = 0; k < q - 1; ++k) log_table[exp_table[k]] = k;
  mul_.assign(q * q, 0);
  for (int a = 1; a < q; ++a)
    for (int b = 1; b < q; ++b)
      mul_[a * q + b] = exp_table[(log_table[a] + log_table[b]) % (q - 1)];
  inv_.assign(q, 0);
  for (int a = 1; a < q; ++a) inv_[a] = exp_table[(q - 1 - log_table[a]) % (q - 1)];
}

int GaloisField::inv(int a) const {
  if (a == 0) throw DesignError("GF(" + std::to_string(q_) + "): 0 has no inverse");
  return inv_[a];
}

}  // namespace tess::design
