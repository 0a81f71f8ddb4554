// Results read back from a report's per_tuple.csv, so that committed reports (which keep no
// result JSON) can be fitted and compared with predictions.
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>

#include "tess/report/csv.hpp"
#include "tess/runtime/advisor_results.hpp"

namespace tess::runtime {

namespace {

int integer_cell(const std::string& text, const std::string& column, const std::string& path,
                 size_t row) {
  try {
    size_t used = 0;
    int v = std::stoi(text, &used);
    if (used == text.size() && v >= 0) return v;
  } catch (const std::exception&) {
  }
  throw std::runtime_error(path + ": row " + std::to_string(row + 2) + ": " + column + " '" + text +
                           "' is not a count");
}

// The mean of per-tuple success over the tuples with in_train == which (NaN: none).
double mean_success(const ResultData& r, bool which) {
  double sum = 0;
  int n = 0;
  for (const TupleSummary& t : r.tuples)
    if (t.in_train == which && t.episodes > 0) sum += t.success(), ++n;
  return n ? sum / n : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace

std::vector<ResultData> results_from_csv(const std::string& path) {
  const report::CsvTable table = report::read_csv(path);
  const int set = table.column("set"), in_train = table.column("in_train"),
            seen = table.column("seen_pairs"), episodes = table.column("episodes"),
            successes = table.column("successes");
  if (set != 0 || in_train < 2)
    throw std::runtime_error(
        path +
        ": expected the columns set, the factors, in_train, seen_pairs, episodes, "
        "successes (a report's per_tuple.csv)");
  std::vector<std::string> factors(table.header.begin() + 1, table.header.begin() + in_train);
  std::vector<ResultData> out;
  std::map<std::string, size_t> index;
  for (size_t i = 0; i < table.rows.size(); ++i) {
    const std::vector<std::string>& row = table.rows[i];
    auto [at, fresh] = index.emplace(row[set], out.size());
    if (fresh) {
      ResultData r;
      r.task = path;
      r.label = row[set];
      r.factors = factors;
      out.push_back(r);
    }
    ResultData& r = out[at->second];
    TupleSummary t;
    t.tuple.assign(row.begin() + 1, row.begin() + in_train);
    t.in_train = row[in_train] == "1";
    t.seen = integer_cell(row[seen], "seen_pairs", path, i);
    t.episodes = integer_cell(row[episodes], "episodes", path, i);
    t.successes = integer_cell(row[successes], "successes", path, i);
    if (t.successes > t.episodes)
      throw std::runtime_error(path + ": row " + std::to_string(i + 2) +
                               " has more successes than episodes");
    r.budget += t.in_train;
    r.episodes += t.episodes;
    r.tuples.push_back(t);
  }
  for (ResultData& r : out) {
    r.trials = r.tuples.empty() ? 0 : r.tuples.front().episodes;
    // The CSV keeps no same-receptacle counts: unknown, not zero.
    const double unknown = std::numeric_limits<double>::quiet_NaN();
    RunSummary s;
    s.same_receptacle = s.same_receptacle_id = s.same_receptacle_ood = unknown;
    int n = 0;
    for (const TupleSummary& t : r.tuples) s.total += t.success(), ++n;
    s.total = n ? s.total / n : std::numeric_limits<double>::quiet_NaN();
    s.id = mean_success(r, true);
    s.ood = mean_success(r, false);
    r.runs = {s};
    r.total = s.total, r.id = s.id, r.ood = s.ood;
    r.same_receptacle = r.same_receptacle_id = r.same_receptacle_ood = unknown;
    r.total_sem = r.id_sem = r.ood_sem = unknown;
    r.seen_correlation = unknown;
  }
  return out;
}

}  // namespace tess::runtime
