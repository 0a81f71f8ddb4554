// The advisor's builtins that read results: fit a coverage model to them, and read_results,
// which brings committed reports back as results.
#include <filesystem>

#include "tess/runtime/advisor_results.hpp"
#include "tess/runtime/design_value.hpp"
#include "tess/runtime/task_value.hpp"

namespace tess::runtime {

using lang::CallArgs;
using lang::Interpreter;
using lang::Type;
using lang::Value;

namespace {

std::string factor_list(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return "(" + out + ")";
}

// The results among the positional arguments (each a result or a list of results).
std::vector<const ResultData*> results_args(const CallArgs& a) {
  std::vector<const ResultData*> out;
  auto take = [&](Value v) {
    v = lang::settle(v);  // a handle of an evaluation still running
    auto* r =
        v.type() == Type::Native ? dynamic_cast<ResultValue*>(v.as<lang::NativeObject>()) : nullptr;
    if (!r)
      a.type_error("results", "results (from evaluate, load or read_results) or lists of them", v);
    out.push_back(&r->data);
  };
  for (size_t i = 0; i < a.size(); ++i) {
    if (a[i].type() == Type::List) {
      for (const Value& v : a[i].as<lang::ListObj>()->items) take(v);
    } else {
      take(a[i]);
    }
  }
  if (out.empty())
    throw lang::Error("fit(): give at least one result, e.g. fit(results) or fit(r1, r2)");
  return out;
}

std::string result_name(const ResultData& r, size_t i) {
  return "result " + std::to_string(i + 1) + (r.label.empty() ? "" : " ('" + r.label + "')");
}

// The space the results span (their factors, each with the levels they name) and each one's
// measurements in it.
std::pair<design::Space, std::vector<design::MeasuredSet>> measured(
    const std::vector<const ResultData*>& rs) {
  design::Space s;
  s.name = "results";
  for (const std::string& f : rs[0]->factors) s.factors.push_back({f, {}});
  for (size_t i = 0; i < rs.size(); ++i) {
    if (rs[i]->factors != rs[0]->factors)
      throw lang::Error("fit(): " + result_name(*rs[i], i) + " has factors " +
                        factor_list(rs[i]->factors) + " but " + result_name(*rs[0], 0) + " has " +
                        factor_list(rs[0]->factors) +
                        "; results from another space need a model of their own");
    for (const TupleSummary& t : rs[i]->tuples)
      for (size_t f = 0; f < t.tuple.size(); ++f)
        if (s.factors[f].find(t.tuple[f]) < 0)
          s.factors[f].levels.push_back({t.tuple[f], std::nullopt});
  }
  if (s.factors.size() < 2)
    throw lang::Error("fit(): the results have fewer than two factors, so no factor pairs");
  std::vector<design::MeasuredSet> sets;
  for (size_t i = 0; i < rs.size(); ++i) {
    design::MeasuredSet m;
    m.label = rs[i]->label;
    for (const TupleSummary& t : rs[i]->tuples) {
      design::Tuple tuple;
      for (size_t f = 0; f < t.tuple.size(); ++f) tuple.push_back(s.factors[f].find(t.tuple[f]));
      if (t.in_train) m.train.push_back(tuple);
      m.tested.push_back({tuple, t.episodes, t.successes});
    }
    if (static_cast<int>(m.train.size()) != rs[i]->budget)
      throw lang::Error("fit(): " + result_name(*rs[i], i) + " was trained on " +
                        std::to_string(rs[i]->budget) + " tuples but evaluated on " +
                        std::to_string(m.train.size()) +
                        " of them, so its training set is unknown; evaluate on a design that holds "
                        "the training set");
    sets.push_back(std::move(m));
  }
  return {std::move(s), std::move(sets)};
}

}  // namespace

void define_fit_builtins(Interpreter& in) {
  in.define("advisor", "fit(results..., ridge: 0.1)",
            "A coverage model: logistic regression of tuple success on which of its factor pairs "
            "training holds, how often, "
            "and how often its levels were seen; maximum likelihood with standard errors.",
            [](Interpreter&, CallArgs& a) {
              std::vector<const ResultData*> rs = results_args(a);
              design::FitOptions o;
              o.ridge = a.get_number(CallArgs::keyword_only, "ridge", o.ridge);
              auto [space, sets] = measured(rs);
              return lang::make_native<ModelValue>(
                  guarded(a, [&] { return design::fit(space, sets, o); }));
            });
  in.define(
      "advisor", "read_results(path)",
      "The results a report's per_tuple.csv holds, one per training set (for fit and for checking "
      "predictions).",
      [](Interpreter&, CallArgs& a) {
        a.expect_count(1, 1);
        const std::string path = a.get_string(0, "path");
        if (!std::filesystem::is_regular_file(path))
          throw lang::Error("read_results(): no file '" + path + "'");
        std::vector<ResultData> rs =
            guarded("read_results", [&] { return results_from_csv(path); });
        std::vector<Value> items;
        for (ResultData& r : rs) items.push_back(lang::make_native<ResultValue>(std::move(r)));
        return lang::make_list(std::move(items));
      });
}

}  // namespace tess::runtime
