// A design: an ordered set of full tuples over one space, with notes on how it was built.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "tess/design/error.hpp"
#include "tess/design/space.hpp"

namespace tess::design {

struct Design {
  std::shared_ptr<const Space> space;
  std::vector<Tuple> rows;         // rows[r][f]: level index of factor f; no kUnset, no repeats
  std::vector<std::string> notes;  // facts a user should know (balance lost, tuples excluded)

  size_t size() const { return rows.size(); }
  // Bounds-checked row access; the error names the index and the size.
  const Tuple& at(long index) const;  // negative counts from the end, as in scripts
  bool contains(const Tuple& t) const;
  auto begin() const { return rows.begin(); }
  auto end() const { return rows.end(); }
};

// Throws a DesignError when `s` cannot hold designs (no factors, a factor without levels,
// repeated factor or level names).
void check_space(const Space& s);

// Throws when two designs are not over the same factors and levels; `what` names the operation.
void check_same_space(const Design& a, const Design& b, const std::string& what);

// The first constraint a full tuple violates, or nullptr.
const Constraint* violated_constraint(const Space& s, const Tuple& t);

// Throws when a full tuple has the wrong width, a level out of range or violates a constraint;
// `which` names it in the message ("row 3", "include row 0").
void check_row(const Space& s, const Tuple& t, const std::string& which);

// True when some valid full tuple agrees with every set entry of `partial`.
bool extendable(const Space& s, Tuple partial);

}  // namespace tess::design
