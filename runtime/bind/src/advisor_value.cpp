// The advisor's builtins that need only the design library: predict a training set's success
// per tuple before collecting it, recommend which tuples to collect, and Gao et al.'s L and
// Stair designs (fit and read_results are in advisor_fit.cpp).
#include "tess/runtime/advisor_value.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "tess/design/basic.hpp"
#include "tess/design/recommend.hpp"
#include "tess/design/strategies.hpp"
#include "tess/runtime/design_value.hpp"
#include "tess/runtime/space_value.hpp"

namespace tess::runtime {

using lang::CallArgs;
using lang::Interpreter;
using lang::Type;
using lang::Value;

namespace {

constexpr size_t kShownRows = 40;  // printing a prediction shows at most this many tuples

std::string percent(double fraction) {
  if (!std::isfinite(fraction)) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f%%", 100 * fraction);
  return buf;
}

// Says how many held-out tuples a fitted model predicts from features its data never held.
std::string extrapolation_note(const design::Prediction& p) {
  std::string names;
  for (const std::string& n : p.unobserved) names += (names.empty() ? "'" : ", '") + n + "'";
  return std::to_string(p.extrapolated) + " held-out tuples have " + names +
         ", which the model's data never held: their predictions take its weight of 0 on trust";
}

Value percent_value(double fraction) {
  return std::isfinite(fraction) ? Value::number(100 * fraction) : Value();
}

const design::CoverageModel* model_arg(const CallArgs& a, const Value* v) {
  if (!v || v->is_nil()) return nullptr;
  if (v->type() == Type::Native)
    if (auto* m = dynamic_cast<ModelValue*>(v->as<lang::NativeObject>())) return &m->model;
  a.type_error("model", "a coverage model (from fit) or nil", *v);
}

// A design over S or a list of tuples of S.
std::vector<design::Tuple> tuples_arg(const CallArgs& a, const design::Space& s, const Value& v,
                                      std::string_view name) {
  if (v.type() == Type::Native)
    if (auto* d = dynamic_cast<DesignValue*>(v.as<lang::NativeObject>())) return d->design.rows;
  if (v.type() != Type::List) a.type_error(name, "a design or a list of tuples", v);
  std::vector<design::Tuple> rows;
  for (const Value& row : v.as<lang::ListObj>()->items)
    rows.push_back(to_tuple(s, row, a.function()));
  return rows;
}

Value model_feature_list(const design::CoverageModel& m) {
  std::vector<Value> items;
  for (size_t i = 0; i < m.weights.size(); ++i) {
    Value rec = lang::make_record();
    rec.as<lang::RecordObj>()->set("name", lang::make_string(m.names[i]));
    rec.as<lang::RecordObj>()->set("weight", Value::number(m.weights[i]));
    rec.as<lang::RecordObj>()->set("se", Value::number(m.se(i)));
    items.push_back(rec);
  }
  return lang::make_list(std::move(items));
}

std::optional<design::Tuple> base_arg(const CallArgs& a, const design::Space& s) {
  const Value* v = a.keyword("base");
  if (!v || v->is_nil()) return std::nullopt;
  return to_tuple(s, *v, a.function());
}

void def(Interpreter& in, const char* signature, const char* doc, lang::NativeFn fn) {
  in.define("advisor", signature, doc, std::move(fn));
}

}  // namespace

std::string ModelValue::repr() const {
  std::string s = design::summary(model);
  while (!s.empty() && s.back() == '\n') s.pop_back();
  return s;
}

std::vector<std::string> ModelValue::field_names() const {
  return {"factors",  "features",       "sets",  "tuples",
          "episodes", "log_likelihood", "ridge", "run_spread"};
}

bool ModelValue::get_field(const std::string& name, Value& out) const {
  if (name == "factors")
    out = string_list(model.factors);
  else if (name == "features")
    out = model_feature_list(model);
  else if (name == "sets")
    out = Value::integer(model.sets);
  else if (name == "tuples")
    out = Value::integer(model.tuples);
  else if (name == "episodes")
    out = Value::integer(model.episodes);
  else if (name == "log_likelihood")
    out = Value::number(model.log_likelihood);
  else if (name == "ridge")
    out = Value::number(model.ridge);
  else if (name == "run_spread")
    out = Value::number(model.run_spread);
  else
    return false;
  return true;
}

std::string PredictionValue::repr() const {
  const design::Prediction& p = prediction;
  const design::Space& s = *space;
  size_t in_train = 0;
  for (const auto& t : p.tuples) in_train += t.in_train;
  std::ostringstream out;
  out << "prediction (" << p.source << ") for " << p.tuples.size() << " tuples, " << in_train
      << " in training\n";
  out << "  ID " << percent(p.id) << "  OOD " << percent(p.ood) << " (95% " << percent(p.ood_lo)
      << " to " << percent(p.ood_hi) << ")";
  if (p.extrapolated) out << "\n  " << extrapolation_note(p);
  // An aligned table: factor columns, then train, seen, predicted success and its interval.
  std::vector<std::vector<std::string>> cells;
  std::vector<std::string> head;
  for (const auto& f : s.factors) head.push_back(f.name);
  for (const char* h : {"train", "seen", "success", "95% interval"}) head.push_back(h);
  cells.push_back(head);
  for (size_t i = 0; i < p.tuples.size() && i < kShownRows; ++i) {
    const auto& t = p.tuples[i];
    std::vector<std::string> row;
    for (size_t f = 0; f < t.tuple.size(); ++f) row.push_back(s.factors[f].levels[t.tuple[f]].name);
    row.push_back(t.in_train ? "yes" : "");
    row.push_back(std::to_string(t.seen));
    row.push_back(percent(t.p));
    row.push_back(percent(t.lo) + " to " + percent(t.hi));
    cells.push_back(row);
  }
  std::vector<size_t> width(head.size(), 0);
  for (const auto& row : cells)
    for (size_t c = 0; c < row.size(); ++c) width[c] = std::max(width[c], row[c].size());
  for (const auto& row : cells) {
    std::string line = " ";
    for (size_t c = 0; c < row.size(); ++c)
      line += " " + row[c] + std::string(width[c] - row[c].size(), ' ');
    while (!line.empty() && line.back() == ' ') line.pop_back();
    out << "\n" << line;
  }
  if (p.tuples.size() > kShownRows)
    out << "\n  ... " << p.tuples.size() - kShownRows << " more tuples";
  return out.str();
}

std::vector<std::string> PredictionValue::field_names() const {
  return {"id", "ood", "ood_lo", "ood_hi", "tuples", "source"};
}

bool PredictionValue::get_field(const std::string& name, Value& out) const {
  const design::Prediction& p = prediction;
  if (name == "id")
    out = percent_value(p.id);
  else if (name == "ood")
    out = percent_value(p.ood);
  else if (name == "ood_lo")
    out = percent_value(p.ood_lo);
  else if (name == "ood_hi")
    out = percent_value(p.ood_hi);
  else if (name == "source")
    out = lang::make_string(p.source);
  else if (name == "tuples") {
    std::vector<Value> items;
    for (const auto& t : p.tuples) {
      Value rec = lang::make_record();
      auto* r = rec.as<lang::RecordObj>();
      r->set("tuple", tuple_value(*space, t.tuple));
      r->set("in_train", Value::boolean(t.in_train));
      r->set("seen", Value::integer(t.seen));
      r->set("success", percent_value(t.p));
      r->set("lo", percent_value(t.lo));
      r->set("hi", percent_value(t.hi));
      items.push_back(rec);
    }
    out = lang::make_list(std::move(items));
  } else {
    return false;
  }
  return true;
}

void define_advisor_builtins(Interpreter& in) {
  def(in, "predict(model, S, train)",
      "Every tuple of S's predicted success with a 95% interval, and the ID and OOD means, for "
      "training set train; "
      "model nil uses the seen-pair prior.",
      [](Interpreter&, CallArgs& a) {
        a.expect_count(3, 3);
        const design::CoverageModel* m = model_arg(a, &a[0]);
        auto s = space_arg(a, 1, "S");
        const design::Design& train = design_arg(a, 2, "train");
        return guarded(a, [&] {
          design::check_same_space(design::Design{s, {}, {}}, train, "predict(S, train)");
          return lang::make_native<PredictionValue>(design::predict(m, *s, train.rows), s);
        });
      });
  def(in, "recommend(S, budget: nil, model: nil, given: nil, seed: nil)",
      "The budget valid tuples (beside the given ones) that maximise predicted OOD success; model "
      "nil uses the "
      "seen-pair prior.",
      [](Interpreter& in, CallArgs& a) {
        a.expect_count(1, 1);
        auto s = space_arg(a, 0, "S");
        const Value* b = a.keyword("budget");
        if (!b || b->is_nil())
          throw lang::Error("recommend(): give budget: B, the number of tuples to collect");
        int64_t budget = a.get_int(CallArgs::keyword_only, "budget");
        if (budget < 1)
          throw lang::Error("recommend(): budget must be 1 or more, got " + std::to_string(budget));
        design::RecommendOptions o;
        o.budget = static_cast<size_t>(budget);
        o.model = model_arg(a, a.keyword("model"));
        if (const Value* g = a.keyword("given"); g && !g->is_nil()) {
          if (g->type() == Type::Native)
            if (auto* d = dynamic_cast<DesignValue*>(g->as<lang::NativeObject>()))
              guarded(a, [&] {
                design::check_same_space(design::Design{s, {}, {}}, d->design,
                                         "recommend(S, given:)");
                return 0;
              });
          o.given = tuples_arg(a, *s, *g, "given");
        }
        o.seed = seed_of(in, a);
        design::Recommendation r = guarded(a, [&] { return design::recommend(*s, o); });
        std::string note = std::string("recommended by the ") +
                           (o.model ? "fitted model" : "seen-pair prior") + " (seed " +
                           std::to_string(o.seed) + "): predicted OOD success " +
                           percent(r.predicted_ood);
        if (!o.given.empty())
          note += ", beside " + std::to_string(o.given.size()) + " given tuples (" +
                  percent(r.given_ood) + " with those alone)";
        if (o.model) {
          std::vector<design::Tuple> train = o.given;
          train.insert(train.end(), r.design.rows.begin(), r.design.rows.end());
          design::Prediction p = design::predict(o.model, *s, train);
          if (p.extrapolated) note += "; " + extrapolation_note(p);
        }
        r.design.notes.push_back(note);
        return lang::make_native<DesignValue>(std::move(r.design));
      });
  def(in, "stair(S, size: nil, base: nil)",
      "Gao et al.'s Stair: from a base tuple, change one factor at a time in turn (to its next "
      "level), keeping the "
      "others; ends when every level is collected, or at size tuples.",
      [](Interpreter&, CallArgs& a) {
        a.expect_count(1, 1);
        auto s = space_arg(a, 0, "S");
        std::optional<size_t> size;
        if (const Value* v = a.keyword("size"); v && !v->is_nil()) {
          int64_t n = a.get_int(CallArgs::keyword_only, "size");
          if (n < 1) throw lang::Error("stair(): size must be 1 or more, got " + std::to_string(n));
          size = static_cast<size_t>(n);
        }
        auto base = base_arg(a, *s);
        return guarded(
            a, [&] { return lang::make_native<DesignValue>(design::stair(*s, size, base)); });
      });
  def(in, "l_shape(S, base: nil)",
      "Gao et al.'s L: a base tuple, then each factor varied alone through its other levels.",
      [](Interpreter&, CallArgs& a) {
        a.expect_count(1, 1);
        auto s = space_arg(a, 0, "S");
        auto base = base_arg(a, *s);
        return guarded(a,
                       [&] { return lang::make_native<DesignValue>(design::l_shape(*s, base)); });
      });
}

}  // namespace tess::runtime
