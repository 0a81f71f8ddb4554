// Exhaustive and explicit designs, and the set algebra over them (order is always stable).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "tess/design/design.hpp"

namespace tess::design {

// Every valid tuple in lexicographic order (first factor slowest). Refuses more than
// `limit` tuples, suggesting covering or sample instead.
Design full(const Space& s, size_t limit = 10'000'000);

// The tuples (i, i, ..., i); every factor must have the same number of levels. Diagonal
// tuples that violate a constraint are left out, with a note.
Design diagonal(const Space& s);

// Explicit rows, by level index or by level name; each is checked against the space.
Design design(const Space& s, const std::vector<Tuple>& rows);
Design design(const Space& s, const std::vector<std::vector<std::string>>& rows);

// Set algebra: a's rows first, in order, then b's new rows (union); a's rows kept or dropped.
Design unite(const Design& a, const Design& b);
Design intersect(const Design& a, const Design& b);
Design subtract(const Design& a, const Design& b);

Design filter(const Design& d, const std::function<bool(const Tuple&)>& keep);

// The design seen through a subset of factors, in the order given; repeated projections are
// merged (first occurrence kept). Constraints over only the kept factors carry over.
Design project(const Design& d, const std::vector<std::string>& factor_names);

// The space restricted to the given factors (indices into s.factors), constraints remapped.
Space subspace(const Space& s, const std::vector<int>& keep);

}  // namespace tess::design
