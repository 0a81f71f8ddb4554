// Covering arrays: every t-tuple of levels that some valid tuple contains appears in at least
// one row. IPOG construction, then simulated annealing removes rows while time allows.
#pragma once

#include <atomic>
#include <cstdint>
#include <vector>

#include "tess/design/design.hpp"

namespace tess::design {

struct CoveringOptions {
  int strength = 2;  // 1..4
  uint64_t seed = 0;
  std::vector<Tuple> include;  // rows forced into the array first (PICT's seeding)
  double time_limit = 1.5;     // seconds of wall clock for the whole search: improvement stops
                               // there, and a construction not finished by then is an error
  const std::atomic<bool>* interrupt = nullptr;  // when set (Ctrl-C), the search stops with an
                                                 // error and clears it, as the interpreter does
  long patience = 0;          // annealing moves per attempted size; 0 picks one from the space
  bool constructions = true;  // use optimal algebraic arrays (OA, Kleitman-Spencer) when they apply
};

struct CoveringResult {
  Design design;
  long required = 0;       // t-tuples some valid tuple contains: all of them are covered
  long excluded = 0;       // t-tuples no valid tuple contains: left out and counted here
  size_t constructed = 0;  // rows after the construction, before improvement
  bool time_bound_hit = false;
  std::string method;  // "Bose OA over GF(4)", "IPOG + annealing", ...
};

// Same seed and options give the same array unless the time bound cut the improvement short.
CoveringResult covering_report(const Space& s, const CoveringOptions& options);
Design covering(const Space& s, const CoveringOptions& options);

}  // namespace tess::design
