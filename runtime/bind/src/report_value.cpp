// `report(results, path)`: an HTML page of PNG plots (success vs budget, seen pairs vs OOD
// success, per-tuple grids, failure flows) with the CSV tables behind them and video links.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>

#include "tess/report/report.hpp"
#include "tess/runtime/advisor_results.hpp"
#include "tess/runtime/result_value.hpp"
#include "tess/runtime/stage_plan.hpp"
#include "tess/runtime/task_value.hpp"

namespace tess::runtime {

using lang::CallArgs;
using lang::Interpreter;
using lang::Type;
using lang::Value;
namespace fs = std::filesystem;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string fixed(double x, int digits = 1) {
  if (!std::isfinite(x)) return "";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", digits, x);
  return buf;
}

std::string name_of(const ResultData& r, size_t i) {
  return r.label.empty() ? "result " + std::to_string(i + 1) : r.label;
}

// The paper's numbers to draw beside tessera's: reference[i] = {id:, ood:, id_sem:, ood_sem:}
// for result i, or nil.
struct Reference {
  double id = kNaN, ood = kNaN, id_sem = kNaN, ood_sem = kNaN;
};

std::vector<Reference> reference_arg(const CallArgs& a, size_t n) {
  std::vector<Reference> out(n);
  const Value* v = a.keyword("reference");
  if (!v || v->is_nil()) return out;
  if (v->type() != Type::List || v->as<lang::ListObj>()->items.size() != n)
    throw lang::Error("report(): reference must be a list with one record (or nil) per result");
  for (size_t i = 0; i < n; ++i) {
    const Value& item = v->as<lang::ListObj>()->items[i];
    if (item.is_nil()) continue;
    if (item.type() != Type::Record)
      a.type_error("reference", "records like {id: 80.4, ood: 78.2}", item);
    auto get = [&](const char* key) {
      const Value* x = item.as<lang::RecordObj>()->find(key);
      if (!x || x->is_nil()) return kNaN;
      if (!x->is_number()) a.type_error(std::string("reference.") + key, "a number", *x);
      return x->as_number();
    };
    out[i] = {get("id"), get("ood"), get("id_sem"), get("ood_sem")};
  }
  return out;
}

void summary_section(report::Page& page, const std::vector<const ResultData*>& rs,
                     const fs::path& dir) {
  std::vector<std::string> header = {"set",         "B",        "ID %",    "ID sem",
                                     "OOD %",       "OOD sem",  "total %", "same-receptacle OOD %",
                                     "seen-pair r", "policies", "episodes"};
  std::vector<std::vector<std::string>> rows;
  for (size_t i = 0; i < rs.size(); ++i) {
    const ResultData& r = *rs[i];
    rows.push_back({name_of(r, i), std::to_string(r.budget), fixed(r.id), fixed(r.id_sem),
                    fixed(r.ood), fixed(r.ood_sem), fixed(r.total), fixed(r.same_receptacle_ood),
                    fixed(r.seen_correlation, 2), std::to_string(r.runs.size()),
                    std::to_string(r.episodes)});
  }
  report::write_csv((dir / "summary.csv").string(), header, rows);
  page.heading("Summary");
  page.table(header, rows, "summary.csv");
}

void budget_plot(report::Page& page, const std::vector<const ResultData*>& rs,
                 const std::vector<Reference>& refs, const fs::path& dir) {
  report::LinePlot plot;
  plot.frame = {"Success by training set", "training set", "success %", 800, 500, 0.0, 100.0};
  report::Series id{"ID", {}, {}, {}, false, report::colors::blue};
  report::Series ood{"OOD", {}, {}, {}, false, report::colors::vermillion};
  report::Series ref_id{"paper ID", {}, {}, {}, true, report::colors::blue};
  report::Series ref_ood{"paper OOD", {}, {}, {}, true, report::colors::vermillion};
  for (size_t i = 0; i < rs.size(); ++i) {
    const ResultData& r = *rs[i];
    plot.x_categories.push_back(name_of(r, i) + " (" + std::to_string(r.budget) + ")");
    const double x = static_cast<double>(i);
    for (auto [s, y, e] : {std::tuple{&id, r.id, r.id_sem}, std::tuple{&ood, r.ood, r.ood_sem},
                           std::tuple{&ref_id, refs[i].id, refs[i].id_sem},
                           std::tuple{&ref_ood, refs[i].ood, refs[i].ood_sem}}) {
      s->x.push_back(x);
      s->y.push_back(y);
      s->err.push_back(std::isfinite(e) ? e : 0.0);
    }
  }
  // A series with no value at all (no OOD tuples, a reference without ID numbers) is left out.
  auto has_values = [](const report::Series& s) {
    return std::any_of(s.y.begin(), s.y.end(), [](double y) { return std::isfinite(y); });
  };
  for (const report::Series* s : {&id, &ood, &ref_id, &ref_ood})
    if (has_values(*s)) plot.series.push_back(*s);
  const bool any_ref = has_values(ref_id) || has_values(ref_ood);
  report::line_plot(plot, (dir / "success_vs_budget.png").string());
  page.heading("Success versus training set");
  page.image("success_vs_budget.png",
             "ID and OOD success (mean and standard error over policies)" +
                 std::string(any_ref ? "; dashed: the paper's published numbers" : ""));
}

void seen_pairs_plot(report::Page& page, const std::vector<const ResultData*>& rs,
                     const fs::path& dir) {
  report::ScatterPlot plot;
  plot.frame = {"Held-out tuples: seen pairs versus success",
                "seen pairs (of the tuple's factor pairs)",
                "OOD success %",
                800,
                500,
                0.0,
                100.0};
  plot.jitter = 0.12;
  plot.mean_line = true;
  plot.integer_x = true;
  std::vector<std::vector<std::string>> rows;
  for (size_t i = 0; i < rs.size(); ++i) {
    report::PointGroup g{name_of(*rs[i], i), {}, {}, report::palette(static_cast<int>(i))};
    for (const TupleSummary& t : rs[i]->tuples)
      if (!t.in_train && t.episodes > 0) {
        g.x.push_back(t.seen);
        g.y.push_back(t.success());
      }
    if (!g.x.empty()) plot.groups.push_back(g);
  }
  if (plot.groups.empty()) return;
  report::scatter_plot(plot, (dir / "seen_pairs_vs_success.png").string());
  page.heading("Seen pairs predict held-out success");
  page.image("seen_pairs_vs_success.png",
             "each point a held-out tuple; lines through the mean at each count");
}

// Two-stage tasks: how often the first object went where the second belongs.
void violations_plot(report::Page& page, const std::vector<const ResultData*>& rs,
                     const fs::path& dir) {
  report::BarPlot plot;
  plot.frame = {"Same-receptacle violations, given a first placement",
                "training set",
                "violations %",
                800,
                500,
                0.0,
                std::nullopt};
  report::BarSeries id{"ID", {}, {}, {}, report::colors::blue},
      ood{"OOD", {}, {}, {}, report::colors::vermillion};
  bool any = false;
  for (size_t i = 0; i < rs.size(); ++i) {
    plot.categories.push_back(name_of(*rs[i], i));
    id.values.push_back(rs[i]->same_receptacle_id);
    ood.values.push_back(rs[i]->same_receptacle_ood);
    any = any || std::isfinite(rs[i]->same_receptacle_id) ||
          std::isfinite(rs[i]->same_receptacle_ood);
  }
  if (!any) return;
  plot.series = {id, ood};
  report::bar_plot(plot, (dir / "same_receptacle.png").string());
  page.heading("Same-receptacle violations");
  page.image("same_receptacle.png",
             "episodes whose first object ended in the second object's receptacle, of those "
             "with a first placement");
}

// Rows are the first factors' level combinations, columns the last factors'.
void tuple_grid(report::Page& page, const ResultData& r, size_t index, const fs::path& dir) {
  const size_t nf = r.factors.size();
  const size_t split = nf == 1 ? 0 : (nf + 1) / 2;
  auto join = [](const std::vector<std::string>& t, size_t lo, size_t hi) {
    std::string s;
    for (size_t f = lo; f < hi; ++f) s += (s.empty() ? "" : ", ") + t[f];
    return s.empty() ? std::string("-") : s;
  };
  report::GridPlot plot;
  plot.title = "Per-tuple success: " + name_of(r, index);
  std::string xl, yl;
  for (size_t f = 0; f < nf; ++f)
    (f < split ? yl : xl) += (f == 0 || f == split ? "" : ", ") + r.factors[f];
  plot.x_label = xl;
  plot.y_label = yl;
  std::map<std::string, int> row_of, col_of;
  for (const TupleSummary& t : r.tuples) {
    const std::string rk = join(t.tuple, 0, split), ck = join(t.tuple, split, nf);
    if (row_of.emplace(rk, static_cast<int>(plot.rows.size())).second) plot.rows.push_back(rk);
    if (col_of.emplace(ck, static_cast<int>(plot.cols.size())).second) plot.cols.push_back(ck);
  }
  plot.values.assign(plot.rows.size(), std::vector<double>(plot.cols.size(), kNaN));
  plot.marked.assign(plot.rows.size(), std::vector<bool>(plot.cols.size(), false));
  for (const TupleSummary& t : r.tuples) {
    const int row = row_of[join(t.tuple, 0, split)], col = col_of[join(t.tuple, split, nf)];
    if (t.episodes > 0) plot.values[row][col] = t.success();
    plot.marked[row][col] = t.in_train;
  }
  plot.height = std::max(400, std::min(1600, 120 + 28 * static_cast<int>(plot.rows.size())));
  plot.width = std::max(700, std::min(1800, 260 + 70 * static_cast<int>(plot.cols.size())));
  const std::string file = "tuples_" + std::to_string(index + 1) + ".png";
  report::grid_plot(plot, (dir / file).string());
  page.image(file, name_of(r, index) +
                       ": outlined cells are training tuples; grey ones were not evaluated");
}

// How episodes ended, stage by stage: all -> stage 1 reached -> ... -> success, with a branch
// to each failure class at the stage it happened in.
void failure_flow(report::Page& page, const ResultData& r, size_t index, const fs::path& dir) {
  const int stages = static_cast<int>(r.stage_names.size());
  if (stages < 2 || r.episodes == 0) return;
  report::FlowPlot plot;
  plot.title = "Where episodes end: " + name_of(r, index);
  plot.width = 1000;
  plot.nodes.push_back({"all episodes", 0, report::colors::axis});
  plot.column_labels.push_back("start");
  std::vector<int> reached_node(stages + 1, 0);
  for (int s = 1; s <= stages; ++s) {
    const std::string& n = r.stage_names[s - 1];
    const std::string kind = n.substr(n.find(':') + 2);
    plot.nodes.push_back({kind + (kind.back() == 'e' ? "d" : "ed"), s, report::colors::green});
    reached_node[s] = static_cast<int>(plot.nodes.size()) - 1;
  }
  std::vector<double> reached(stages + 1, 0.0);
  for (const auto& [key, count] : r.flow) {
    const int k = std::stoi(key.substr(0, key.find(':')));
    for (int s = 1; s <= k; ++s) reached[s] += count;
  }
  for (int s = 1; s <= stages; ++s)
    if (reached[s] > 0) plot.links.push_back({reached_node[s - 1], reached_node[s], reached[s]});
  for (const auto& [key, count] : r.flow) {
    const int k = std::stoi(key.substr(0, key.find(':')));
    const std::string cls = key.substr(key.find(':') + 1);
    const bool success = cls == "none";
    plot.nodes.push_back({success ? "success" : cls, success ? stages + 1 : k + 1,
                          success ? report::colors::blue : report::colors::vermillion});
    plot.links.push_back(
        {reached_node[k], static_cast<int>(plot.nodes.size()) - 1, static_cast<double>(count)});
  }
  int columns = 0;
  for (const report::FlowNode& n : plot.nodes) columns = std::max(columns, n.column + 1);
  for (int c = 1; c < columns; ++c)
    plot.column_labels.push_back(c <= stages ? "stage " + std::to_string(c) : "end");
  const std::string file = "flow_" + std::to_string(index + 1) + ".png";
  report::flow_plot(plot, (dir / file).string());
  page.image(file, name_of(r, index) +
                       ": episodes flowing through the stages; red branches are failure classes");
}

void per_tuple_csv(const std::vector<const ResultData*>& rs, const fs::path& dir) {
  std::vector<std::string> header = {"set"};
  if (!rs.empty()) header.insert(header.end(), rs[0]->factors.begin(), rs[0]->factors.end());
  header.insert(header.end(), {"in_train", "seen_pairs", "episodes", "successes", "success_pct"});
  std::vector<std::vector<std::string>> rows;
  for (size_t i = 0; i < rs.size(); ++i)
    for (const TupleSummary& t : rs[i]->tuples) {
      if (t.tuple.size() + 6 != header.size()) continue;  // a result of another task
      std::vector<std::string> row = {name_of(*rs[i], i)};
      row.insert(row.end(), t.tuple.begin(), t.tuple.end());
      row.insert(row.end(),
                 {t.in_train ? "1" : "0", std::to_string(t.seen), std::to_string(t.episodes),
                  std::to_string(t.successes), fixed(t.success())});
      rows.push_back(row);
    }
  report::write_csv((dir / "per_tuple.csv").string(), header, rows);
}

}  // namespace

void define_report_builtins(Interpreter& in) {
  in.define(
      "experiments",
      "report(results, path, title: \"tessera report\", reference: nil, predictions: nil)",
      "Writes an HTML page with PNG plots and CSV tables of a list of results into folder path "
      "(relative paths are under --out); returns the page's path. predictions (from predict, one "
      "per result) add "
      "predicted against measured success.",
      [](Interpreter& in, CallArgs& a) {
        a.expect_count(2, 2);
        const Value& list = a.get(0, "results");
        // In a plan, results not made yet have nothing to report; the plan goes on past it.
        auto planned_report = [&] {
          return lang::make_string("<report " + a.get_string(1, "path") +
                                   ": planned, not written>");
        };
        if (is_planned(list)) return planned_report();
        std::vector<const ResultData*> rs;
        if (list.type() == Type::Native &&
            dynamic_cast<ResultValue*>(list.as<lang::NativeObject>())) {
          rs.push_back(&dynamic_cast<ResultValue*>(list.as<lang::NativeObject>())->data);
        } else {
          if (list.type() != Type::List) a.type_error("results", "a list of results", list);
          for (Value& v : list.as<lang::ListObj>()->items) {
            v = lang::settle(v);  // a handle of an evaluation still running
            if (is_planned(v)) return planned_report();
            auto* r = v.type() == Type::Native
                          ? dynamic_cast<ResultValue*>(v.as<lang::NativeObject>())
                          : nullptr;
            if (!r) a.type_error("results", "a list of results", v);
            rs.push_back(&r->data);
          }
        }
        if (rs.empty()) throw lang::Error("report(): no results to report");
        std::vector<Reference> refs = reference_arg(a, rs.size());
        std::vector<const PredictionValue*> predictions = predictions_arg(a, rs.size());
        fs::path dir = a.get_string(1, "path");
        if (dir.is_relative()) dir = fs::path(in.options().out_dir) / dir;
        const std::string title = a.get_string(CallArgs::keyword_only, "title", "tessera report");
        return guarded("report", [&] {
          fs::create_directories(dir);
          report::Page page(title);
          summary_section(page, rs, dir);
          budget_plot(page, rs, refs, dir);
          seen_pairs_plot(page, rs, dir);
          prediction_section(page, rs, predictions, dir);
          violations_plot(page, rs, dir);
          page.heading("Per-tuple success");
          for (size_t i = 0; i < rs.size(); ++i) tuple_grid(page, *rs[i], i, dir);
          page.heading("Failure flows");
          for (size_t i = 0; i < rs.size(); ++i) failure_flow(page, *rs[i], i, dir);
          per_tuple_csv(rs, dir);
          page.paragraph("Per-tuple numbers: per_tuple.csv.");
          std::vector<report::Link> videos;
          for (size_t i = 0; i < rs.size(); ++i)
            for (const std::string& v : rs[i]->videos)
              videos.push_back({name_of(*rs[i], i) + ": " + fs::path(v).stem().string(),
                                fs::absolute(v).string()});
          if (!videos.empty()) {
            page.heading("Rollout videos");
            page.links(videos);
          }
          const fs::path index = dir / "index.html";
          page.write(index.string());
          return lang::make_string(index.string());
        });
      });
}

}  // namespace tess::runtime
