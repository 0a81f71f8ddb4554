// `space` blocks become design::Space values; constraint names are checked against the factors
// and their levels, with suggestions.
#include "tess/runtime/space_value.hpp"

#include <set>

namespace tess::runtime {

using lang::CallArgs;
using lang::Diagnostic;
using lang::ScriptError;
using lang::SourcePos;
using lang::SpaceSpec;
using lang::Type;
using lang::Value;

namespace {

std::string joined(const std::vector<std::string>& xs) {
  std::string out;
  for (size_t i = 0; i < xs.size(); ++i) {
    if (i) out += ", ";
    out += xs[i];
  }
  return out;
}

[[noreturn]] void fail_at(SourcePos pos, const std::string& message) {
  throw ScriptError(Diagnostic{pos, message, {}});
}

std::vector<std::string> level_names(const design::Factor& f) {
  std::vector<std::string> out;
  for (const auto& l : f.levels) out.push_back(l.name);
  return out;
}

std::vector<std::string> factor_names(const design::Space& s) {
  std::vector<std::string> out;
  for (const auto& f : s.factors) out.push_back(f.name);
  return out;
}

design::Level to_level(const Value& v) {
  design::Level l;
  switch (v.type()) {
    case Type::String:
      l.name = v.as<lang::StringObj>()->text;
      break;
    case Type::Int:
      l.name = std::to_string(v.as_int());
      l.number = static_cast<double>(v.as_int());
      break;
    case Type::Float:
      l.name = lang::format_float(v.as_float());
      l.number = v.as_float();
      break;
    case Type::Bool:
      l.name = v.as_bool() ? "true" : "false";
      break;
    default:
      l.name = lang::str(v);
      break;
  }
  return l;
}

class ConstraintBuilder {
 public:
  explicit ConstraintBuilder(const design::Space& s) : s_(s) {}

  design::Constraint build(const SpaceSpec::Cond& c) {
    using K = SpaceSpec::Cond::Kind;
    design::Constraint out;
    switch (c.kind) {
      case K::And:
      case K::Or:
      case K::Implies: {
        out.kind = c.kind == K::And  ? design::Constraint::Kind::And
                   : c.kind == K::Or ? design::Constraint::Kind::Or
                                     : design::Constraint::Kind::Implies;
        out.kids.push_back(build(c.kids[0]));
        out.kids.push_back(build(c.kids[1]));
        return out;
      }
      case K::Not:
        out.kind = design::Constraint::Kind::Not;
        out.kids.push_back(build(c.kids[0]));
        return out;
      case K::Literal:
        if (c.literal.is_bool()) {
          out.kind = design::Constraint::Kind::Bool;
          out.value = c.literal.as_bool();
          return out;
        }
        fail_at(c.pos,
                "a constraint must be a comparison, got the constant " + lang::repr(c.literal));
      case K::Name:
        fail_at(c.pos, "a constraint must be a comparison such as '" + c.name +
                           " != x', got the bare name '" + c.name + "'");
      case K::List:
        fail_at(c.pos, "a list is not a constraint");
      case K::In:
        return membership(c);
      case K::Compare:
        return comparison(c);
    }
    fail_at(c.pos, "bad constraint");
  }

 private:
  int factor_of(const SpaceSpec::Cond& c) const {
    return c.kind == SpaceSpec::Cond::Kind::Name ? s_.find_factor(c.name) : -1;
  }

  // A constant side, checked against the levels of the factor on the other side.
  design::Term constant(const SpaceSpec::Cond& c, int other) {
    using K = SpaceSpec::Cond::Kind;
    design::Term t;
    if (c.kind != K::Name && c.kind != K::Literal)
      fail_at(c.pos, "expected a factor or a level here");
    const design::Factor* f = other >= 0 ? &s_.factors[other] : nullptr;
    if (c.kind == K::Literal && c.literal.is_number()) {
      t.kind = design::Term::Kind::Number;
      t.number = c.literal.as_number();
      t.text = to_level(c.literal).name;
      return t;
    }
    std::string name = c.kind == K::Name ? c.name : to_level(c.literal).name;
    if (f && f->find(name) < 0) {
      if (c.kind == K::Name) {
        std::vector<std::string> candidates = factor_names(s_);
        for (auto& l : level_names(*f)) candidates.push_back(l);
        fail_at(c.pos, "unknown factor or level '" + name + "'" + lang::suggest(name, candidates) +
                           "; factor '" + f->name + "' has levels " + joined(level_names(*f)));
      }
      fail_at(c.pos, "'" + name + "' is not a level of factor '" + f->name + "'" +
                         lang::suggest(name, level_names(*f)));
    }
    t.kind = design::Term::Kind::Level;
    t.text = name;
    return t;
  }

  design::Term factor_term(int f) {
    design::Term t;
    t.kind = design::Term::Kind::Factor;
    t.factor = f;
    return t;
  }

  void require_numeric(int f, SourcePos pos, const std::string& op) {
    for (const auto& l : s_.factors[f].levels)
      if (!l.number)
        fail_at(pos, "'" + op + "' needs numeric levels, but factor '" + s_.factors[f].name +
                         "' has the level '" + l.name + "' (use == or != for names)");
  }

  design::Constraint comparison(const SpaceSpec::Cond& c) {
    design::Constraint out;
    out.kind = design::Constraint::Kind::Compare;
    static const std::pair<const char*, design::CmpOp> ops[] = {
        {"==", design::CmpOp::Eq}, {"!=", design::CmpOp::Ne}, {"<", design::CmpOp::Lt},
        {"<=", design::CmpOp::Le}, {">", design::CmpOp::Gt},  {">=", design::CmpOp::Ge}};
    for (auto& [text, op] : ops)
      if (c.op == text) out.cmp = op;
    int a = factor_of(c.kids[0]), b = factor_of(c.kids[1]);
    if (a < 0 && b < 0) {
      const auto& side = c.kids[0].kind == SpaceSpec::Cond::Kind::Name ? c.kids[0] : c.kids[1];
      std::string shown =
          side.kind == SpaceSpec::Cond::Kind::Name ? side.name : lang::repr(side.literal);
      fail_at(side.pos, "unknown factor '" + shown + "'" + lang::suggest(shown, factor_names(s_)) +
                            "; a constraint must name a factor of space " + s_.name);
    }
    out.lhs = a >= 0 ? factor_term(a) : constant(c.kids[0], b);
    out.rhs = b >= 0 ? factor_term(b) : constant(c.kids[1], a);
    bool ordering = out.cmp != design::CmpOp::Eq && out.cmp != design::CmpOp::Ne;
    if (ordering) {
      if (a >= 0) require_numeric(a, c.kids[0].pos, c.op);
      if (b >= 0) require_numeric(b, c.kids[1].pos, c.op);
      for (const design::Term* t : {&out.lhs, &out.rhs})
        if (t->kind == design::Term::Kind::Level)
          fail_at(c.pos, "'" + c.op + "' compares numbers, not the level '" + t->text + "'");
    }
    return out;
  }

  design::Constraint membership(const SpaceSpec::Cond& c) {
    design::Constraint out;
    out.kind = design::Constraint::Kind::In;
    int f = factor_of(c.kids[0]);
    if (f < 0) {
      std::string shown = c.kids[0].kind == SpaceSpec::Cond::Kind::Name
                              ? c.kids[0].name
                              : lang::repr(c.kids[0].literal);
      fail_at(c.kids[0].pos, "'in' needs a factor on its left, got '" + shown + "'" +
                                 lang::suggest(shown, factor_names(s_)));
    }
    out.lhs = factor_term(f);
    for (const auto& item : c.kids[1].kids) {
      int g = factor_of(item);
      out.set.push_back(g >= 0 ? factor_term(g) : constant(item, f));
    }
    return out;
  }

  const design::Space& s_;
};

}  // namespace

Value level_value(const design::Level& level) {
  if (level.number) {
    double d = *level.number;
    if (d == static_cast<double>(static_cast<int64_t>(d)) &&
        level.name.find('.') == std::string::npos)
      return Value::integer(static_cast<int64_t>(d));
    return Value::number(d);
  }
  if (level.name == "true" || level.name == "false") return Value::boolean(level.name == "true");
  return lang::make_string(level.name);
}

Value make_space(lang::Interpreter&, const SpaceSpec& spec) {
  auto space = std::make_shared<design::Space>();
  space->name = spec.name;
  if (spec.factors.empty()) fail_at(spec.pos, "space " + spec.name + " declares no factors");
  for (const auto& f : spec.factors) {
    design::Factor factor;
    factor.name = f.name;
    if (f.levels.empty()) fail_at(f.pos, "factor '" + f.name + "' has no levels");
    std::set<std::string> seen;
    for (size_t i = 0; i < f.levels.size(); ++i) {
      design::Level level = to_level(f.levels[i]);
      if (!seen.insert(level.name).second)
        fail_at(f.level_pos[i],
                "level '" + level.name + "' appears twice in factor '" + f.name + "'");
      factor.levels.push_back(level);
    }
    space->factors.push_back(std::move(factor));
  }
  ConstraintBuilder builder(*space);
  for (const auto& c : spec.constraints) {
    design::Constraint built = builder.build(c);
    built.source = c.text;
    space->constraints.push_back(std::move(built));
  }
  return Value(new SpaceValue(std::move(space)));
}

std::string SpaceValue::repr() const {
  std::string out = "space " + space->name + " {\n";
  size_t width = 0;
  for (const auto& f : space->factors) width = std::max(width, f.name.size());
  for (const auto& f : space->factors) {
    out += "  " + f.name + ":" + std::string(width - f.name.size() + 1, ' ') + "[" +
           joined(level_names(f)) + "]\n";
  }
  for (const auto& c : space->constraints) out += "  require " + c.source + "\n";
  return out + "}";
}

bool SpaceValue::get_field(const std::string& name, Value& out) const {
  if (name == "name") {
    out = lang::make_string(space->name);
    return true;
  }
  if (name == "factors") {
    std::vector<Value> names;
    for (const auto& f : space->factors) names.push_back(lang::make_string(f.name));
    out = lang::make_list(std::move(names));
    return true;
  }
  int f = space->find_factor(name);
  if (f < 0) return false;
  out = Value(new FactorValue(space, f));
  return true;
}

std::vector<std::string> SpaceValue::field_names() const {
  std::vector<std::string> out = {"name", "factors"};
  for (const auto& f : space->factors) out.push_back(f.name);
  return out;
}

bool SpaceValue::equals(const NativeObject& other) const {
  auto* o = dynamic_cast<const SpaceValue*>(&other);
  return o && o->space == space;
}

bool SpaceValue::index(lang::Interpreter&, const Value& key, Value& out) const {
  int f = -1;
  if (key.type() == Type::String) {
    const std::string& name = key.as<lang::StringObj>()->text;
    f = space->find_factor(name);
    if (f < 0)
      throw lang::Error("space " + space->name + " has no factor '" + name + "'" +
                        lang::suggest(name, factor_names(*space)));
  } else if (key.is_int()) {
    int64_t n = static_cast<int64_t>(space->factors.size());
    int64_t i = key.as_int() < 0 ? key.as_int() + n : key.as_int();
    if (i < 0 || i >= n)
      throw lang::Error("factor index " + std::to_string(key.as_int()) + " out of range (space " +
                        space->name + " has " + std::to_string(n) + " factors)");
    f = static_cast<int>(i);
  } else {
    throw lang::Error("a space is indexed by a factor name or number, got " + lang::type_name(key));
  }
  out = Value(new FactorValue(space, f));
  return true;
}

bool SpaceValue::length(int64_t& out) const {
  out = static_cast<int64_t>(space->factors.size());
  return true;
}

std::string FactorValue::repr() const {
  const auto& f = space->factors[factor];
  return "factor " + space->name + "." + f.name + " [" + joined(level_names(f)) + "]";
}

bool FactorValue::get_field(const std::string& name, Value& out) const {
  const auto& f = space->factors[factor];
  if (name == "name") {
    out = lang::make_string(f.name);
    return true;
  }
  if (name == "levels") {
    std::vector<Value> levels;
    for (const auto& l : f.levels) levels.push_back(level_value(l));
    out = lang::make_list(std::move(levels));
    return true;
  }
  return false;
}

bool FactorValue::length(int64_t& out) const {
  out = static_cast<int64_t>(space->factors[factor].levels.size());
  return true;
}

bool FactorValue::index(lang::Interpreter&, const Value& key, Value& out) const {
  const auto& levels = space->factors[factor].levels;
  if (!key.is_int())
    throw lang::Error("a factor's index must be an int, got " + lang::type_name(key));
  int64_t i = key.as_int() < 0 ? key.as_int() + static_cast<int64_t>(levels.size()) : key.as_int();
  if (i < 0 || i >= static_cast<int64_t>(levels.size()))
    throw lang::Error("factor index " + std::to_string(key.as_int()) + " out of range (size " +
                      std::to_string(levels.size()) + ")");
  out = level_value(levels[static_cast<size_t>(i)]);
  return true;
}

std::shared_ptr<const design::Space> space_arg(const CallArgs& a, size_t i, std::string_view name) {
  const Value& v = a.get(i, name);
  if (v.type() == Type::Native)
    if (auto* s = dynamic_cast<SpaceValue*>(v.as<lang::NativeObject>())) return s->space;
  a.type_error(name, "a space", v);
}

design::Tuple to_tuple(const design::Space& s, const Value& v, const std::string& function) {
  design::Tuple t(s.factors.size(), design::kUnset);
  auto assign = [&](size_t f, const Value& level) {
    std::string text = to_level(level).name;
    int l = s.factors[f].find(text);
    if (l < 0)
      throw lang::Error(function + "(): '" + text + "' is not a level of factor '" +
                        s.factors[f].name + "'" + lang::suggest(text, level_names(s.factors[f])));
    t[f] = l;
  };
  if (v.type() == Type::List) {
    const auto& items = v.as<lang::ListObj>()->items;
    if (items.size() != s.factors.size())
      throw lang::Error(function + "(): a tuple of space " + s.name + " has " +
                        std::to_string(s.factors.size()) + " levels (" + joined(factor_names(s)) +
                        "), got " + std::to_string(items.size()));
    for (size_t f = 0; f < items.size(); ++f) assign(f, items[f]);
    return t;
  }
  if (v.type() == Type::Record) {
    for (const auto& [field, level] : v.as<lang::RecordObj>()->fields) {
      int f = s.find_factor(field);
      if (f < 0)
        throw lang::Error(function + "(): space " + s.name + " has no factor '" + field + "'" +
                          lang::suggest(field, factor_names(s)));
      assign(static_cast<size_t>(f), level);
    }
    for (size_t f = 0; f < t.size(); ++f)
      if (t[f] == design::kUnset)
        throw lang::Error(function + "(): the tuple gives no level for factor '" +
                          s.factors[f].name + "'");
    return t;
  }
  throw lang::Error(function + "(): a tuple is a list of levels or a record {factor: level}, got " +
                    lang::type_name(v));
}

void define_space_builtins(lang::Interpreter& in) {
  in.define(
      "designs", "check(S, tuple)",
      "Whether a full tuple (list of levels, or record factor: level) satisfies S's constraints.",
      [](lang::Interpreter&, CallArgs& a) {
        a.expect_count(2, 2);
        auto s = space_arg(a, 0, "S");
        return Value::boolean(s->valid(to_tuple(*s, a.get(1, "tuple"), a.function())));
      });
}

}  // namespace tess::runtime
