// Results as JSON, and the statistics over runs: means, standard errors, the seen-pair
// correlation.
#include "tess/experiment/result.hpp"

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace tess::experiment {

using nlohmann::json;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

json number(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }
double number(const json& j) { return j.is_null() ? kNaN : j.get<double>(); }

std::pair<double, double> mean_sem(const std::vector<double>& xs) {
  std::vector<double> v;
  for (double x : xs)
    if (std::isfinite(x)) v.push_back(x);
  if (v.empty()) return {kNaN, kNaN};
  double m = 0;
  for (double x : v) m += x;
  m /= v.size();
  if (v.size() < 2) return {m, kNaN};  // one policy: no spread to estimate
  double ss = 0;
  for (double x : v) ss += (x - m) * (x - m);
  return {m, std::sqrt(ss / (v.size() - 1) / v.size())};
}

double pearson(const std::vector<double>& x, const std::vector<double>& y) {
  const size_t n = x.size();
  if (n < 2) return kNaN;
  double mx = 0, my = 0;
  for (size_t i = 0; i < n; ++i) mx += x[i], my += y[i];
  mx /= n, my /= n;
  double sxy = 0, sxx = 0, syy = 0;
  for (size_t i = 0; i < n; ++i) {
    sxy += (x[i] - mx) * (y[i] - my);
    sxx += (x[i] - mx) * (x[i] - mx);
    syy += (y[i] - my) * (y[i] - my);
  }
  return sxx > 0 && syy > 0 ? sxy / std::sqrt(sxx * syy) : kNaN;
}

}  // namespace

RunSummary add_run(ResultData& r, const EvalResult& e) {
  for (size_t i = 0; i < e.tuples.size(); ++i) {
    r.tuples[i].episodes += e.tuples[i].episodes;
    r.tuples[i].successes += e.tuples[i].successes;
  }
  r.stage_reached.resize(r.stage_names.size());
  RunSummary run{
      e.total, e.id, e.ood, e.same_receptacle_rate, e.same_receptacle_id, e.same_receptacle_ood,
      {}};
  for (const Episode& ep : e.episodes) {
    int reached = 0;
    for (size_t k = 0; k < ep.outcome.reached.size(); ++k)
      if (ep.outcome.reached[k]) {
        reached = static_cast<int>(k) + 1;
        if (k < r.stage_reached.size()) ++r.stage_reached[k];
      }
    const std::string cls =
        sim::failure_name(ep.outcome.success ? sim::Failure::none : ep.outcome.failure);
    ++r.failures[cls];
    ++run.failures[cls];
    ++r.flow[std::to_string(reached) + ":" + cls];
    ++r.episodes;
    if (!ep.video.empty()) r.videos.push_back(ep.video);
  }
  return run;
}

void finish(ResultData& r) {
  std::vector<double> total, id, ood, same, same_id, same_ood;
  for (const RunSummary& s : r.runs) {
    total.push_back(s.total);
    id.push_back(s.id);
    ood.push_back(s.ood);
    same.push_back(s.same_receptacle);
    same_id.push_back(s.same_receptacle_id);
    same_ood.push_back(s.same_receptacle_ood);
  }
  std::tie(r.total, r.total_sem) = mean_sem(total);
  std::tie(r.id, r.id_sem) = mean_sem(id);
  std::tie(r.ood, r.ood_sem) = mean_sem(ood);
  r.same_receptacle = mean_sem(same).first;
  r.same_receptacle_id = mean_sem(same_id).first;
  r.same_receptacle_ood = mean_sem(same_ood).first;
  std::vector<double> seen, success;
  for (const TupleSummary& t : r.tuples)
    if (!t.in_train) {
      seen.push_back(t.seen);
      success.push_back(t.success());
    }
  r.seen_correlation = pearson(seen, success);
}

std::string to_json(const ResultData& r) {
  json tuples = json::array(), runs = json::array();
  for (const TupleSummary& t : r.tuples)
    tuples.push_back({{"tuple", t.tuple},
                      {"in_train", t.in_train},
                      {"seen", t.seen},
                      {"episodes", t.episodes},
                      {"successes", t.successes}});
  for (const RunSummary& s : r.runs) {
    json run = json::object();
    for (const RunNumber& f : kRunNumbers) run[f.name] = number(s.*f.member);
    run["failures"] = s.failures;
    runs.push_back(run);
  }
  json j{{"format", "tessera-result-1"},
         {"task", r.task},
         {"label", r.label},
         {"factors", r.factors},
         {"stage_names", r.stage_names},
         {"budget", r.budget},
         {"trials", r.trials},
         {"runs", runs},
         {"tuples", tuples},
         {"stage_reached", r.stage_reached},
         {"failures", r.failures},
         {"flow", r.flow},
         {"episodes", r.episodes},
         {"videos", r.videos}};
  for (const ResultNumber& f : kResultNumbers) j[f.name] = number(r.*f.member);
  return j.dump(1);
}

ResultData result_from_json(const std::string& text, const std::string& path) {
  try {
    json j = json::parse(text);
    if (j.at("format") != "tessera-result-1") throw std::runtime_error("not a tessera result");
    ResultData r;
    r.task = j.at("task");
    r.label = j.at("label");
    r.factors = j.at("factors").get<std::vector<std::string>>();
    r.stage_names = j.at("stage_names").get<std::vector<std::string>>();
    r.budget = j.at("budget");
    r.trials = j.at("trials");
    for (const json& s : j.at("runs")) {
      RunSummary run;
      for (const RunNumber& f : kRunNumbers) run.*f.member = number(s.at(f.name));
      if (s.contains("failures"))  // absent from results cached before it was recorded
        run.failures = s.at("failures").get<std::map<std::string, int>>();
      r.runs.push_back(run);
    }
    for (const json& t : j.at("tuples"))
      r.tuples.push_back({t.at("tuple").get<std::vector<std::string>>(), t.at("in_train"),
                          t.at("seen"), t.at("episodes"), t.at("successes")});
    r.stage_reached = j.at("stage_reached").get<std::vector<int>>();
    r.failures = j.at("failures").get<std::map<std::string, int>>();
    r.flow = j.at("flow").get<std::map<std::string, int>>();
    r.episodes = j.at("episodes");
    r.videos = j.at("videos").get<std::vector<std::string>>();
    finish(r);  // the summary (means, standard errors, seen-pair correlation) follows from runs and
                // tuples
    return r;
  } catch (const std::exception& e) {
    throw std::runtime_error("result '" + path + "': " + e.what());
  }
}

}  // namespace tess::experiment
