// Gao et al.'s L and Stair collection strategies over a constrained space.
#include "tess/design/strategies.hpp"

#include <algorithm>
#include <numeric>
#include <set>

#include "tess/design/basic.hpp"

namespace tess::design {

namespace {

Tuple base_tuple(const Space& s, const std::optional<Tuple>& base, const char* what) {
  if (base) {
    try {
      check_row(s, *base, std::string(what) + ": base");
    } catch (const DesignError& e) {
      throw DesignError(std::string(e.what()) + "; give a base that check(S, base) accepts");
    }
    return *base;
  }
  Design all = full(s);
  if (all.rows.empty())
    throw DesignError(std::string(what) + ": no tuple satisfies every constraint of the space");
  return all.rows.front();
}

}  // namespace

Design l_shape(const Space& s, std::optional<Tuple> base) {
  check_space(s);
  Tuple b = base_tuple(s, base, "l_shape");
  Design d;
  d.space = std::make_shared<const Space>(s);
  d.rows.push_back(b);
  int dropped = 0;
  for (size_t f = 0; f < s.factors.size(); ++f)
    for (int l = 0; l < static_cast<int>(s.factors[f].levels.size()); ++l) {
      if (l == b[f]) continue;
      Tuple t = b;
      t[f] = l;
      if (s.valid(t))
        d.rows.push_back(t);
      else
        ++dropped;
    }
  if (dropped)
    d.notes.push_back(std::to_string(dropped) +
                      " tuple(s) of the L violate the constraints and were left out");
  return d;
}

Design stair(const Space& s, std::optional<size_t> size, std::optional<Tuple> base) {
  check_space(s);
  Tuple t = base_tuple(s, base, "stair");
  const Design all = full(s);
  if (size && (*size < 1 || *size > all.rows.size()))
    throw DesignError("stair: size must be 1 to " + std::to_string(all.rows.size()) +
                      ", the valid tuples (got " + std::to_string(*size) + ")");
  // The levels a stair without size must collect: those some valid tuple uses.
  std::set<std::pair<size_t, int>> missing;
  for (const Tuple& row : all.rows)
    for (size_t f = 0; f < row.size(); ++f) missing.insert({f, row[f]});
  Design d;
  d.space = std::make_shared<const Space>(s);
  std::set<Tuple> taken;
  auto collect = [&](const Tuple& row) {
    d.rows.push_back(row);
    taken.insert(row);
    for (size_t f = 0; f < row.size(); ++f) missing.erase({f, row[f]});
  };
  collect(t);
  auto done = [&] { return size ? d.rows.size() >= *size : missing.empty(); };
  // A lap lasts k * lcm(levels) steps at most and collects at least its first tuple, so this
  // bound is never reached; it guards the loop all the same (saturating at 2^40 steps).
  const size_t k = s.factors.size();
  size_t period = 1;
  for (const Factor& f : s.factors)
    period = std::min<size_t>(std::lcm(period, f.levels.size()), size_t{1} << 20);
  const size_t limit = std::min<size_t>((all.rows.size() + 1) * period * k, size_t{1} << 40);
  int skipped = 0;
  // A lap of the stair comes back to where it began after lcm-many steps; the next lap starts
  // at the first valid tuple not yet collected, so a long stair keeps finding new tuples.
  Tuple lap_start = t;
  size_t phase = 0;
  for (size_t step = 0; !done() && step < limit; ++step, ++phase) {
    size_t f = phase % k;
    t[f] = (t[f] + 1) % static_cast<int>(s.factors[f].levels.size());
    if (t == lap_start) {
      auto fresh = std::find_if(all.rows.begin(), all.rows.end(),
                                [&](const Tuple& row) { return !taken.count(row); });
      if (fresh == all.rows.end()) break;
      t = lap_start = *fresh;
      phase = static_cast<size_t>(-1);  // the new lap moves the first factor first
      collect(t);
    } else if (!s.valid(t)) {
      ++skipped;
    } else if (!taken.count(t)) {
      collect(t);
    }
  }
  if (!done()) {
    if (size)
      throw DesignError("stair: the stair from " + s.tuple_text(d.rows.front()) + " reaches only " +
                        std::to_string(d.rows.size()) +
                        " distinct valid tuples; ask for a smaller size or another base");
    d.notes.push_back("the stair reaches no valid tuple with " + std::to_string(missing.size()) +
                      " of the levels; add them with design(S, ...)");
  }
  if (skipped)
    d.notes.push_back(std::to_string(skipped) +
                      " step(s) of the stair violate the constraints and were not collected");
  return d;
}

}  // namespace tess::design
