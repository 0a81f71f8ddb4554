// Finite field GF(q) for prime powers q: elements 0..q-1 are base-p coefficient vectors,
// multiplied through exp/log tables of a primitive polynomial found by search.
#pragma once

#include <vector>

namespace tess::design {

class GaloisField {
 public:
  // Throws DesignError when q is not a prime power in 2..256.
  explicit GaloisField(int q);

  int order() const { return q_; }
  int characteristic() const { return p_; }
  int add(int a, int b) const { return add_[a * q_ + b]; }
  int mul(int a, int b) const { return mul_[a * q_ + b]; }
  int neg(int a) const { return neg_[a]; }
  int inv(int a) const;  // a != 0
  // The coefficients c_0..c_{m-1} of the primitive polynomial x^m + ... used (for tests).
  const std::vector<int>& modulus() const { return modulus_; }

  // q == p^m with p prime; sets p and m when they are given.
  static bool is_prime_power(int q, int* p = nullptr, int* m = nullptr);
  // The smallest prime power >= n.
  static int next_prime_power(int n);

 private:
  int q_, p_, m_;
  std::vector<int> add_, mul_, neg_, inv_;  // add_, mul_: q x q tables
  std::vector<int> modulus_;
};

}  // namespace tess::design
