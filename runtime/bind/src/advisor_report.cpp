// The report's advisor section: predicted against measured success, per training set (OOD
// means) and per tuple, for the results that come with a prediction.
#include <cmath>
#include <cstdio>
#include <map>

#include "tess/report/report.hpp"
#include "tess/runtime/advisor_results.hpp"

namespace tess::runtime {

namespace fs = std::filesystem;
using lang::CallArgs;
using lang::Type;
using lang::Value;

namespace {

std::string fixed(double x) {
  if (!std::isfinite(x)) return "";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", x);
  return buf;
}

std::string set_name(const ResultData& r, size_t i) {
  return r.label.empty() ? "result " + std::to_string(i + 1) : r.label;
}

// The prediction of each of the result's tuples, matched by level names (NaN: none).
std::vector<double> per_tuple(const ResultData& r, const PredictionValue& p) {
  std::map<std::vector<std::string>, double> by_levels;
  const design::Space& s = *p.space;
  for (const design::TuplePrediction& t : p.prediction.tuples) {
    std::vector<std::string> levels;
    for (size_t f = 0; f < t.tuple.size(); ++f)
      levels.push_back(s.factors[f].levels[t.tuple[f]].name);
    by_levels[levels] = 100 * t.p;
  }
  std::vector<double> out;
  for (const TupleSummary& t : r.tuples) {
    auto it = by_levels.find(t.tuple);
    out.push_back(it == by_levels.end() ? std::nan("") : it->second);
  }
  return out;
}

}  // namespace

std::vector<const PredictionValue*> predictions_arg(const CallArgs& a, size_t n) {
  std::vector<const PredictionValue*> out(n, nullptr);
  const Value* v = a.keyword("predictions");
  if (!v || v->is_nil()) return out;
  if (v->type() != Type::List || v->as<lang::ListObj>()->items.size() != n)
    throw lang::Error(
        "report(): predictions must be a list with one prediction (or nil) per result");
  for (size_t i = 0; i < n; ++i) {
    const Value& item = v->as<lang::ListObj>()->items[i];
    if (item.is_nil()) continue;
    auto* p = item.type() == Type::Native
                  ? dynamic_cast<PredictionValue*>(item.as<lang::NativeObject>())
                  : nullptr;
    if (!p) a.type_error("predictions", "predictions (from predict) or nil", item);
    out[i] = p;
  }
  return out;
}

void prediction_section(report::Page& page, const std::vector<const ResultData*>& rs,
                        const std::vector<const PredictionValue*>& ps, const fs::path& dir) {
  report::ScatterPlot sets, tuples;
  sets.frame = {"OOD success per training set: predicted versus measured",
                "predicted OOD success %",
                "measured OOD success %",
                800,
                500,
                0.0,
                100.0};
  tuples.frame = {"Held-out tuples: predicted versus measured",
                  "predicted success %",
                  "measured success %",
                  800,
                  500,
                  0.0,
                  100.0};
  std::vector<std::vector<std::string>> rows, csv;
  for (size_t i = 0; i < rs.size(); ++i) {
    if (!ps[i]) continue;
    const ResultData& r = *rs[i];
    const design::Prediction& p = ps[i]->prediction;
    report::Color color = report::palette(static_cast<int>(i));
    if (std::isfinite(r.ood) && std::isfinite(p.ood))
      sets.groups.push_back({set_name(r, i), {100 * p.ood}, {r.ood}, color});
    report::PointGroup g{set_name(r, i), {}, {}, color};
    std::vector<double> predicted = per_tuple(r, *ps[i]);
    for (size_t t = 0; t < r.tuples.size(); ++t) {
      if (r.tuples[t].episodes == 0 || !std::isfinite(predicted[t])) continue;
      std::vector<std::string> line = {set_name(r, i)};
      line.insert(line.end(), r.tuples[t].tuple.begin(), r.tuples[t].tuple.end());
      line.insert(line.end(), {r.tuples[t].in_train ? "1" : "0", fixed(predicted[t]),
                               fixed(r.tuples[t].success())});
      csv.push_back(line);
      if (r.tuples[t].in_train) continue;
      g.x.push_back(predicted[t]);
      g.y.push_back(r.tuples[t].success());
    }
    if (!g.x.empty()) tuples.groups.push_back(g);
    rows.push_back({set_name(r, i), std::to_string(r.budget), fixed(r.ood), fixed(100 * p.ood),
                    fixed(100 * p.ood_lo) + " to " + fixed(100 * p.ood_hi), p.source});
  }
  if (rows.empty()) return;
  page.heading("Predicted against measured");
  if (!sets.groups.empty()) {
    report::scatter_plot(sets, (dir / "predicted_vs_measured_sets.png").string());
    page.image("predicted_vs_measured_sets.png",
               "each point a training set: the advisor's OOD mean against the measured one");
  }
  if (!tuples.groups.empty()) {
    report::scatter_plot(tuples, (dir / "predicted_vs_measured_tuples.png").string());
    page.image("predicted_vs_measured_tuples.png", "each point a held-out tuple");
  }
  std::vector<std::string> header = {"set"};
  for (const std::string& f : rs[0]->factors) header.push_back(f);
  header.insert(header.end(), {"in_train", "predicted_pct", "measured_pct"});
  report::write_csv((dir / "predicted_per_tuple.csv").string(), header, csv);
  page.table({"set", "B", "measured OOD %", "predicted OOD %", "95% interval", "from"}, rows,
             "predicted_per_tuple.csv");
}

}  // namespace tess::runtime
