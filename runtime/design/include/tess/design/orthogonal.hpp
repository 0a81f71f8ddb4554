// Orthogonal arrays from algebraic constructions (not search): Rao-Hamming / Bose for
// strength 2, Bush for higher strengths, zero-sum arrays for t+1 factors; mixed levels by
// collapsing the symbols of a larger array.
#pragma once

#include <vector>

#include "tess/design/design.hpp"

namespace tess::design {

// A raw array: rows x columns of symbols 0..q-1.
using Array = std::vector<std::vector<int>>;

// OA(q^n, (q^n - 1)/(q - 1), q, 2): columns are the points of PG(n-1, q), unit vectors first;
// n = 2 is Bose's construction. q must be a prime power.
Array rao_hamming(int q, int n);

// OA(q^t, q + 1, q, t) for t <= q: rows are polynomials of degree < t over GF(q), columns
// their values at each field element, then the leading coefficient (the point at infinity).
// For t = 3 and even q one more column (the linear coefficient) keeps strength 3, because
// the conic and both points at infinity form a hyperoval: q + 2 columns.
Array bush(int q, int t);
size_t bush_columns(int q, int t);

// OA(v^t, t + 1, v, t) over Z_v for any v: the last column is the sum of the others mod v.
Array zero_sum(int v, int t);

// An orthogonal array of the given strength for the space's factors; the error says why
// none exists and suggests covering. Notes record collapsed levels and lost balance.
// `min_symbols` asks for a base array over at least that many symbols (0: the levels decide).
Design orthogonal(const Space& s, int strength = 2, int min_symbols = 0);

}  // namespace tess::design
