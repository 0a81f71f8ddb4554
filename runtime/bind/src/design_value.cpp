// The design builtins of LANGUAGE.md (full, diagonal, orthogonal, covering, sample, cover_pairs,
// design, filter, project, csv, json, coverage, shift, pict) over the design library.
#include "tess/runtime/design_value.hpp"

#include "tess/runtime/space_value.hpp"

namespace tess::runtime {

using lang::CallArgs;
using lang::Interpreter;
using lang::Type;
using lang::Value;

namespace {

constexpr size_t kShownRows = 40;  // printing a design shows at most this many rows

Value wrap(design::Design d) { return lang::make_native<DesignValue>(std::move(d)); }

// Tables end with a line break; a printed value does not.
std::string without_newline(std::string s) {
  while (!s.empty() && s.back() == '\n') s.pop_back();
  return s;
}

std::vector<std::string> names_arg(const CallArgs& a, size_t i, std::string_view name) {
  std::vector<std::string> out;
  for (const Value& v : a.get_list(i, name)->items) {
    if (v.type() != Type::String) a.type_error(name, "a list of factor names", v);
    out.push_back(v.as<lang::StringObj>()->text);
  }
  return out;
}

int strength_arg(const CallArgs& a, size_t i, int max) {
  int64_t t = a.get_int(i, "strength", 2);
  if (t < 1 || t > max)
    throw lang::Error(a.function() + "(): strength must be 1 to " + std::to_string(max) + ", got " +
                      std::to_string(t));
  return static_cast<int>(t);
}

std::vector<design::Tuple> rows_arg(const design::Space& s, const CallArgs& a, size_t i,
                                    std::string_view name) {
  std::vector<design::Tuple> rows;
  const Value& v = a.get(i, name);
  if (v.type() == Type::Native)
    if (auto* d = dynamic_cast<DesignValue*>(v.as<lang::NativeObject>())) return d->design.rows;
  if (v.type() != Type::List) a.type_error(name, "a list of tuples or a design", v);
  for (const Value& row : v.as<lang::ListObj>()->items)
    rows.push_back(to_tuple(s, row, a.function()));
  return rows;
}

}  // namespace

lang::Value string_list(const std::vector<std::string>& xs) {
  std::vector<Value> out;
  for (const std::string& x : xs) out.push_back(lang::make_string(x));
  return lang::make_list(std::move(out));
}

namespace {

std::vector<std::string> factor_names(const design::Space& s, const std::vector<int>& factors) {
  std::vector<std::string> out;
  for (int f : factors) out.push_back(s.factors[f].name);
  return out;
}

class CoverageValue : public lang::NativeObject {
 public:
  explicit CoverageValue(design::CoverageReport r) : report(std::move(r)) {}
  std::string type_name() const override { return "coverage"; }
  std::string repr() const override { return without_newline(design::to_table(report)); }
  std::vector<std::string> field_names() const override {
    return {"rows", "totals", "histogram", "strength"};
  }
  bool get_field(const std::string& name, Value& out) const override {
    const design::Space& s = *report.space;
    if (name == "strength") {
      out = Value::integer(report.strength);
      return true;
    }
    if (name == "histogram") {
      std::vector<Value> h;
      for (long c : report.histogram) h.push_back(Value::integer(c));
      out = lang::make_list(std::move(h));
      return true;
    }
    if (name == "rows") {
      std::vector<Value> rows;
      for (const auto& r : report.rows) {
        Value rec = lang::make_record();
        rec.as<lang::RecordObj>()->set("tuple", tuple_value(s, r.tuple));
        rec.as<lang::RecordObj>()->set("in_train", Value::boolean(r.in_train));
        rec.as<lang::RecordObj>()->set("seen", Value::integer(r.seen));
        rows.push_back(rec);
      }
      out = lang::make_list(std::move(rows));
      return true;
    }
    if (name == "totals") {
      std::vector<Value> totals;
      for (const auto& t : report.totals) {
        Value rec = lang::make_record();
        rec.as<lang::RecordObj>()->set("factors", string_list(factor_names(s, t.factors)));
        rec.as<lang::RecordObj>()->set("test_combinations", Value::integer(t.test_tuples));
        rec.as<lang::RecordObj>()->set("seen", Value::integer(t.seen));
        rec.as<lang::RecordObj>()->set("test_tuples_seen", Value::integer(t.test_rows_seen));
        totals.push_back(rec);
      }
      out = lang::make_list(std::move(totals));
      return true;
    }
    return false;
  }
  design::CoverageReport report;
};

class ShiftValue : public lang::NativeObject {
 public:
  explicit ShiftValue(design::ShiftReport r) : report(std::move(r)) {}
  std::string type_name() const override { return "shift"; }
  std::string repr() const override { return without_newline(design::to_table(report)); }
  std::vector<std::string> field_names() const override { return {"factors"}; }
  bool get_field(const std::string& name, Value& out) const override {
    if (name != "factors") return false;
    std::vector<Value> factors;
    for (const auto& f : report.factors) {
      Value rec = lang::make_record();
      rec.as<lang::RecordObj>()->set("name", lang::make_string(f.name));
      rec.as<lang::RecordObj>()->set("marginal", Value::number(f.marginal));
      rec.as<lang::RecordObj>()->set("compositional", Value::number(f.compositional));
      rec.as<lang::RecordObj>()->set("unsupported", Value::integer(f.unsupported));
      factors.push_back(rec);
    }
    out = lang::make_list(std::move(factors));
    return true;
  }
  design::ShiftReport report;
};

void def(Interpreter& in, const char* signature, const char* doc, lang::NativeFn fn) {
  in.define("designs", signature, doc, std::move(fn));
}

}  // namespace

Value tuple_value(const design::Space& s, const design::Tuple& t) {
  Value rec = lang::make_record();
  for (size_t f = 0; f < s.factors.size(); ++f)
    rec.as<lang::RecordObj>()->fields.emplace_back(s.factors[f].name,
                                                   level_value(s.factors[f].levels[t[f]]));
  return rec;
}

const design::Design& design_arg(const CallArgs& a, size_t i, std::string_view name) {
  const Value& v = a.get(i, name);
  if (v.type() == Type::Native)
    if (auto* d = dynamic_cast<DesignValue*>(v.as<lang::NativeObject>())) return d->design;
  a.type_error(name, "a design", v);
}

std::string DesignValue::repr() const {
  return without_newline(design::to_table(design, kShownRows));
}

bool DesignValue::get_field(const std::string& name, Value& out) const {
  if (name == "space") {
    out = lang::make_native<SpaceValue>(design.space);
    return true;
  }
  if (name == "notes") {
    out = string_list(design.notes);
    return true;
  }
  if (name == "factors") {
    std::vector<std::string> names;
    for (const auto& f : design.space->factors) names.push_back(f.name);
    out = string_list(names);
    return true;
  }
  if (name == "rows") {
    std::vector<Value> rows;
    for (const auto& t : design.rows) rows.push_back(tuple_value(*design.space, t));
    out = lang::make_list(std::move(rows));
    return true;
  }
  return false;
}

bool DesignValue::length(int64_t& out) const {
  out = static_cast<int64_t>(design.size());
  return true;
}

bool DesignValue::index(Interpreter&, const Value& key, Value& out) const {
  if (!key.is_int())
    throw lang::Error("a design's index must be an int, got " + lang::type_name(key));
  try {
    out = tuple_value(*design.space, design.at(static_cast<long>(key.as_int())));
  } catch (const design::DesignError& e) {
    throw lang::Error(e.what());
  }
  return true;
}

bool DesignValue::binary(Interpreter&, char op, const Value& other, Value& out) const {
  const DesignValue* b = other.type() == Type::Native
                             ? dynamic_cast<DesignValue*>(other.as<lang::NativeObject>())
                             : nullptr;
  if (!b || (op != '|' && op != '&' && op != '-')) return false;
  try {
    out = wrap(op == '|'   ? design::unite(design, b->design)
               : op == '&' ? design::intersect(design, b->design)
                           : design::subtract(design, b->design));
  } catch (const design::DesignError& e) {
    throw lang::Error(e.what());
  }
  return true;
}

bool DesignValue::contains(Interpreter&, const Value& item, bool& out) const {
  design::Tuple t = to_tuple(*design.space, item, "in");
  out = std::find(design.rows.begin(), design.rows.end(), t) != design.rows.end();
  return true;
}

bool DesignValue::equals(const NativeObject& other) const {
  auto* o = dynamic_cast<const DesignValue*>(&other);
  if (!o || o->design.rows != design.rows) return false;
  const auto& fa = design.space->factors;
  const auto& fb = o->design.space->factors;
  if (fa.size() != fb.size()) return false;
  for (size_t f = 0; f < fa.size(); ++f) {
    if (fa[f].name != fb[f].name || fa[f].levels.size() != fb[f].levels.size()) return false;
    for (size_t l = 0; l < fa[f].levels.size(); ++l)
      if (fa[f].levels[l].name != fb[f].levels[l].name) return false;
  }
  return true;
}

uint64_t seed_of(Interpreter& in, const CallArgs& a) {
  int64_t seed = a.get_int(CallArgs::keyword_only, "seed", in.options().seed);
  if (seed < 0)
    throw lang::Error(a.function() + "(): seed must be 0 or more, got " + std::to_string(seed));
  return static_cast<uint64_t>(seed);
}

void define_design_builtins(Interpreter& in) {
  def(in, "full(S)", "Every valid tuple of S, first factor slowest.",
      [](Interpreter&, CallArgs& a) {
        a.expect_count(1, 1);
        return guarded(a, [&] { return wrap(design::full(*space_arg(a, 0, "S"))); });
      });
  def(in, "diagonal(S)", "The tuples (i-th level of every factor); all factors of one size.",
      [](Interpreter&, CallArgs& a) {
        a.expect_count(1, 1);
        return guarded(a, [&] { return wrap(design::diagonal(*space_arg(a, 0, "S"))); });
      });
  def(in, "orthogonal(S, strength: 2)",
      "An orthogonal array: every t-tuple of levels equally often; an error says why none exists.",
      [](Interpreter&, CallArgs& a) {
        a.expect_count(1, 2);
        return guarded(a, [&] {
          return wrap(design::orthogonal(*space_arg(a, 0, "S"), strength_arg(a, 1, 6)));
        });
      });
  def(in, "covering(S, strength: 2, seed: nil, include: nil, time_limit: 1.5)",
      "A small covering array honouring the constraints: every valid t-tuple at least once; "
      "include forces rows in.",
      [](Interpreter& in, CallArgs& a) {
        a.expect_count(1, 1);
        auto s = space_arg(a, 0, "S");
        design::CoveringOptions o;
        o.strength = strength_arg(a, lang::CallArgs::keyword_only, 4);
        o.seed = seed_of(in, a);
        if (const Value* inc = a.keyword("include"); inc && !inc->is_nil())
          o.include = rows_arg(*s, a, lang::CallArgs::keyword_only, "include");
        o.time_limit = a.get_number(lang::CallArgs::keyword_only, "time_limit", 1.5);
        if (!(o.time_limit > 0)) throw lang::Error("covering(): time_limit must be positive");
        o.interrupt = &Interpreter::interrupt_requested;  // Ctrl-C stops a long search
        return guarded(a, [&] { return wrap(design::covering(*s, o)); });
      });
  def(in, "sample(S, n, cover: \"marginals\", seed: nil)",
      "n random valid tuples that cover every level of every factor (cover: \"none\" for plain "
      "random).",
      [](Interpreter& in, CallArgs& a) {
        a.expect_count(2, 2);
        auto s = space_arg(a, 0, "S");
        int64_t n = a.get_int(1, "n");
        if (n < 0) throw lang::Error("sample(): n must be 0 or more");
        return guarded(a, [&] {
          return wrap(design::sample(*s, static_cast<size_t>(n),
                                     design::parse_sample_cover(a.get_string(
                                         lang::CallArgs::keyword_only, "cover", "marginals")),
                                     seed_of(in, a)));
        });
      });
  def(in, "cover_pairs(S, factors, distinct: 4, size: 12, seed: nil)",
      "size tuples whose pairs on the two factors take exactly distinct values (the paper's CovK "
      "sets).",
      [](Interpreter& in, CallArgs& a) {
        a.expect_count(2, 2);
        auto s = space_arg(a, 0, "S");
        int64_t distinct = a.get_int(lang::CallArgs::keyword_only, "distinct", 4),
                size = a.get_int(lang::CallArgs::keyword_only, "size", 12);
        if (distinct < 1 || size < 1)
          throw lang::Error("cover_pairs(): distinct and size must be positive");
        return guarded(a, [&] {
          return wrap(design::cover_pairs(*s, names_arg(a, 1, "factors"),
                                          static_cast<size_t>(distinct), static_cast<size_t>(size),
                                          seed_of(in, a)));
        });
      });
  def(in, "design(S, rows)",
      "Explicit tuples (lists of levels or records), each checked against S.",
      [](Interpreter&, CallArgs& a) {
        a.expect_count(2, 2);
        auto s = space_arg(a, 0, "S");
        std::vector<design::Tuple> rows = rows_arg(*s, a, 1, "rows");
        return guarded(a, [&] { return wrap(design::design(*s, rows)); });
      });
  def(in, "project(D, factors)",
      "The design seen through some factors (what a policy is told); repeats merged.",
      [](Interpreter&, CallArgs& a) {
        a.expect_count(2, 2);
        return guarded(a, [&] {
          return wrap(design::project(design_arg(a, 0, "D"), names_arg(a, 1, "factors")));
        });
      });
  def(in, "csv(D)",
      "The design as CSV: a header of factor names, then one row of level names per tuple.",
      [](Interpreter&, CallArgs& a) {
        a.expect_count(1, 1);
        return lang::make_string(design::to_csv(design_arg(a, 0, "D")));
      });
  def(in, "json(D)", "The design as JSON: space, factors, rows as {factor: level}, notes.",
      [](Interpreter&, CallArgs& a) {
        a.expect_count(1, 1);
        return lang::make_string(design::to_json(design_arg(a, 0, "D")));
      });
  def(in, "coverage(train, test, strength: 2)",
      "For each test tuple, which of its t-tuples train contains (the seen-pair count), and "
      "totals.",
      [](Interpreter&, CallArgs& a) {
        a.expect_count(2, 3);
        return guarded(a, [&] {
          return lang::make_native<CoverageValue>(design::coverage(
              design_arg(a, 0, "train"), design_arg(a, 1, "test"), strength_arg(a, 2, 4)));
        });
      });
  def(in, "shift(train, test)",
      "Proposition 1's marginal and compositional shift terms per factor (p uniform on train, q on "
      "test).",
      [](Interpreter&, CallArgs& a) {
        a.expect_count(2, 2);
        return guarded(a, [&] {
          return lang::make_native<ShiftValue>(
              design::shift(design_arg(a, 0, "train"), design_arg(a, 1, "test")));
        });
      });
  def(in, "pict(path)",
      "A space read from a Microsoft PICT model file (parameters, IF/THEN/ELSE, invariants).",
      [](Interpreter&, CallArgs& a) {
        a.expect_count(1, 1);
        return guarded(a, [&] {
          return lang::make_native<SpaceValue>(
              std::make_shared<const design::Space>(design::read_pict(a.get_string(0, "path"))));
        });
      });

  // filter(D, f) keeps a design a design; on lists it is the core filter.
  auto list_filter = in.find_builtin("filter");
  def(in, "filter(xs, f)", "The items (or a design's tuples) x for which f(x) is true, in order.",
      [list_filter](Interpreter& in, CallArgs& a) {
        a.expect_count(2, 2);
        const Value& first = a[0];
        auto* d = first.type() == Type::Native
                      ? dynamic_cast<DesignValue*>(first.as<lang::NativeObject>())
                      : nullptr;
        if (!d) return list_filter->fn(in, a);
        const Value& f = a.get_function(1, "f");
        return guarded(a, [&] {
          return wrap(design::filter(d->design, [&](const design::Tuple& t) {
            Value keep = in.call(f, {tuple_value(*d->design.space, t)});
            if (!keep.is_bool())
              throw lang::Error("filter(): the function must return a bool, got " +
                                lang::type_name(keep));
            return keep.as_bool();
          }));
        });
      });
}

}  // namespace tess::runtime
