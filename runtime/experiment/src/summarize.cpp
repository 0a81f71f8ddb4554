// The evaluation metrics from finished episodes: per-tuple and per-stage counts, failure
// classes, total / ID / OOD success and the paper's same-container violation rate.
#include <cmath>
#include <limits>
#include <stdexcept>

#include "tess/experiment/evaluate.hpp"

namespace tess::experiment {

namespace {

constexpr int kFailures = static_cast<int>(sim::Failure::timeout) + 1;

double percent(long part, long whole) {
  return whole > 0 ? 100.0 * static_cast<double>(part) / static_cast<double>(whole)
                   : std::numeric_limits<double>::quiet_NaN();
}

// The first place stage, when the task has at least two (the two-stage task), else -1.
int first_of_two_placements(const sim::Task& task) {
  int first = -1, places = 0;
  for (int s = 0; s < static_cast<int>(task.size()); ++s)
    if (task[static_cast<std::size_t>(s)].kind == sim::StageKind::place && places++ == 0) first = s;
  return places >= 2 ? first : -1;
}

}  // namespace

EvalResult summarize(const EvalSpec& spec, std::vector<Episode> episodes) {
  EvalResult r;
  r.tuples.resize(spec.tuples.size());
  for (std::size_t i = 0; i < spec.tuples.size(); ++i) {
    r.tuples[i].stage_reached.assign(spec.tuples[i].task.size(), 0);
    r.tuples[i].failures.assign(kFailures, 0);
  }
  // Counts over all, ID, OOD: episodes, successes, first placements, same-receptacle errors.
  long n[3] = {}, ok[3] = {}, placed[3] = {}, same[3] = {};
  for (const Episode& e : episodes) {
    if (e.tuple < 0 || e.tuple >= static_cast<int>(spec.tuples.size()))
      throw std::invalid_argument("summarize: episode of tuple " + std::to_string(e.tuple) +
                                  ", the spec has " + std::to_string(spec.tuples.size()));
    const EvalTuple& t = spec.tuples[static_cast<std::size_t>(e.tuple)];
    TupleResult& tr = r.tuples[static_cast<std::size_t>(e.tuple)];
    const sim::Outcome& o = e.outcome;
    if (o.reached.size() != t.task.size())
      throw std::invalid_argument(
          "summarize: " + tuple_name(t) + " trial " + std::to_string(e.trial) + " has " +
          std::to_string(o.reached.size()) + " stages, its task " + std::to_string(t.task.size()));
    if (static_cast<int>(o.failure) < 0 || static_cast<int>(o.failure) >= kFailures)
      throw std::invalid_argument("summarize: " + tuple_name(t) + " trial " +
                                  std::to_string(e.trial) + " has an unknown failure class " +
                                  std::to_string(static_cast<int>(o.failure)));
    ++tr.episodes;
    tr.successes += o.success;
    for (std::size_t s = 0; s < o.reached.size(); ++s)
      tr.stage_reached[s] += o.reached[s].has_value();
    ++tr.failures[static_cast<std::size_t>(o.failure)];
    // The first object, picked, then in some receptacle: the right one, or a wrong one at once.
    bool first_placed = false, same_error = false;
    if (const int p = first_of_two_placements(t.task); p >= 0) {
      const bool picked = p == 0 || o.reached[static_cast<std::size_t>(p - 1)].has_value();
      const bool misplaced = picked && !o.reached[static_cast<std::size_t>(p)] &&
                             (o.failure == sim::Failure::wrong_receptacle ||
                              o.failure == sim::Failure::same_receptacle);
      first_placed = o.reached[static_cast<std::size_t>(p)].has_value() || misplaced;
      same_error = misplaced && o.failure == sim::Failure::same_receptacle;
    }
    tr.first_placements += first_placed;
    for (int k : {0, t.in_train ? 1 : 2}) {
      ++n[k];
      ok[k] += o.success;
      placed[k] += first_placed;
      same[k] += same_error;
    }
  }
  r.total = percent(ok[0], n[0]);
  r.id = percent(ok[1], n[1]);
  r.ood = percent(ok[2], n[2]);
  r.same_receptacle_rate = percent(same[0], placed[0]);
  r.same_receptacle_id = percent(same[1], placed[1]);
  r.same_receptacle_ood = percent(same[2], placed[2]);
  r.episodes = std::move(episodes);
  return r;
}

}  // namespace tess::experiment
