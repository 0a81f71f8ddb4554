// The data-collection strategies of Gao et al. (RSS 2024) as designs: L and Stair. (Their
// Diagonal is diagonal(S).)
#pragma once

#include <optional>

#include "tess/design/design.hpp"

namespace tess::design {

// L: a base tuple, then each factor varied alone from it, through all its other levels (in
// level order, factor by factor). Tuples that violate a constraint are left out with a note.
// The base defaults to the first valid tuple.
Design l_shape(const Space& s, std::optional<Tuple> base = std::nullopt);

// Stair: from the base, step through the factors in turn, moving each to its next level
// (cyclically) and keeping the others, so consecutive tuples differ in one factor. Steps
// that reach an invalid or repeated tuple are taken but not collected; when a lap returns to
// where it began, the next lap starts at the first valid tuple not yet collected. Without `size`
// the stair ends once every level that a valid tuple uses has been collected; with it, after `size`
// tuples.
Design stair(const Space& s, std::optional<size_t> size = std::nullopt,
             std::optional<Tuple> base = std::nullopt);

}  // namespace tess::design
