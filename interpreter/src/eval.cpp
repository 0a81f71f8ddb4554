// Evaluation of every syntax-tree node. Break / continue / return set Machine::control, which
// blocks and loops check after each statement.
#include <cmath>

#include "machine.hpp"

namespace tess::lang {

const char* op_text(Op op) {
  switch (op) {
    case Op::Add:
      return "+";
    case Op::Sub:
      return "-";
    case Op::Mul:
      return "*";
    case Op::Div:
      return "/";
    case Op::FloorDiv:
      return "//";
    case Op::Mod:
      return "%";
    case Op::Eq:
      return "==";
    case Op::Ne:
      return "!=";
    case Op::Lt:
      return "<";
    case Op::Le:
      return "<=";
    case Op::Gt:
      return ">";
    case Op::Ge:
      return ">=";
    case Op::In:
      return "in";
    case Op::NotIn:
      return "not in";
    case Op::Range:
      return "..";
    case Op::Union:
      return "|";
    case Op::Intersect:
      return "&";
    case Op::Neg:
      return "-";
    case Op::Not:
      return "not";
  }
  return "?";
}

namespace {

bool pending(const Machine& m) { return m.control != Machine::Control::None; }

[[noreturn]] void operand_error(Machine& m, SourcePos pos, Op op, const Value& a, const Value& b) {
  std::string hint;
  if (op == Op::Add && (a.type() == Type::String || b.type() == Type::String))
    hint = " (to build a string, use \"${x}\" or str(x))";
  m.fail(pos, std::string("cannot apply '") + op_text(op) + "' to " + type_name(a) + " and " +
                  type_name(b) + hint);
}

bool truth(Machine& m, const Value& v, SourcePos pos, const char* what) {
  if (!v.is_bool())
    m.fail(pos, std::string(what) + " must be a bool, got " + type_name(v) + " " + repr(v));
  return v.as_bool();
}

int compare_values(Machine& m, SourcePos pos, Op op, const Value& a, const Value& b) {
  if (a.is_int() && b.is_int()) return a.as_int() < b.as_int() ? -1 : a.as_int() > b.as_int();
  if (a.is_number() && b.is_number()) {
    double x = a.as_number(), y = b.as_number();
    if (std::isnan(x) || std::isnan(y)) m.fail(pos, "cannot order nan");
    return x < y ? -1 : x > y;
  }
  if (a.type() == Type::String && b.type() == Type::String)
    return a.as<StringObj>()->text.compare(b.as<StringObj>()->text) < 0
               ? -1
               : a.as<StringObj>()->text.compare(b.as<StringObj>()->text) > 0;
  operand_error(m, pos, op, a, b);
}

bool contains(Machine& m, SourcePos pos, const Value& item, const Value& container) {
  switch (container.type()) {
    case Type::List:
      try {
        for (const Value& v : container.as<ListObj>()->items)
          if (values_equal(v, item)) return true;
      } catch (const Error& e) {
        m.fail(pos, e);  // a cyclic or too deeply nested list, as '==' reports it
      }
      return false;
    case Type::Record:
      if (item.type() != Type::String)
        m.fail(pos, "a record's keys are strings, got " + type_name(item));
      return container.as<RecordObj>()->find(item.as<StringObj>()->text) != nullptr;
    case Type::String:
      if (item.type() != Type::String)
        m.fail(pos, "'in' a string needs a string, got " + type_name(item));
      return container.as<StringObj>()->text.find(item.as<StringObj>()->text) != std::string::npos;
    case Type::Range: {
      auto* r = container.as<RangeObj>();
      if (item.is_int()) return item.as_int() >= r->lo && item.as_int() <= r->hi;
      if (item.is_float()) {
        double f = item.as_float();
        return f == std::floor(f) && f >= static_cast<double>(r->lo) &&
               f <= static_cast<double>(r->hi);
      }
      return false;
    }
    case Type::Native: {
      bool out = false;
      try {
        if (container.as<NativeObject>()->contains(m.in, item, out)) return out;
      } catch (const Error& e) {
        m.fail(pos, e);
      }
      break;
    }
    default:
      break;
  }
  m.fail(pos, "cannot use 'in' with " + type_name(container));
}

template <class F>
Value checked(Machine& m, SourcePos pos, F op, int64_t x, int64_t y) {
  int64_t r;
  if (op(x, y, &r)) m.fail(pos, "integer overflow");
  return Value::integer(r);
}

Value arithmetic(Machine& m, SourcePos pos, Op op, const Value& a, const Value& b) {
  if (a.is_int() && b.is_int()) {
    int64_t x = a.as_int(), y = b.as_int();
    auto add = [](int64_t p, int64_t q, int64_t* r) { return __builtin_add_overflow(p, q, r); };
    auto sub = [](int64_t p, int64_t q, int64_t* r) { return __builtin_sub_overflow(p, q, r); };
    auto mul = [](int64_t p, int64_t q, int64_t* r) { return __builtin_mul_overflow(p, q, r); };
    switch (op) {
      case Op::Add:
        return checked(m, pos, add, x, y);
      case Op::Sub:
        return checked(m, pos, sub, x, y);
      case Op::Mul:
        return checked(m, pos, mul, x, y);
      case Op::Div:
        if (y == 0) m.fail(pos, "division by zero");
        return Value::number(static_cast<double>(x) / static_cast<double>(y));
      case Op::FloorDiv:
      case Op::Mod: {
        if (y == 0) m.fail(pos, op == Op::Mod ? "modulo by zero" : "division by zero");
        if (x == INT64_MIN && y == -1) {
          if (op == Op::Mod) return Value::integer(0);
          m.fail(pos, "integer overflow");
        }
        int64_t q = x / y, rem = x % y;
        if (rem != 0 && ((rem < 0) != (y < 0))) {
          --q;
          rem += y;
        }  // floor, like Python
        return Value::integer(op == Op::Mod ? rem : q);
      }
      default:
        break;
    }
  }
  if (a.is_number() && b.is_number()) {
    double x = a.as_number(), y = b.as_number();
    switch (op) {
      case Op::Add:
        return Value::number(x + y);
      case Op::Sub:
        return Value::number(x - y);
      case Op::Mul:
        return Value::number(x * y);
      case Op::Div:
        if (y == 0) m.fail(pos, "division by zero");
        return Value::number(x / y);
      case Op::FloorDiv:
        if (y == 0) m.fail(pos, "division by zero");
        return Value::number(std::floor(x / y));
      case Op::Mod: {
        if (y == 0) m.fail(pos, "modulo by zero");
        double r = std::fmod(x, y);
        if (r != 0 && ((r < 0) != (y < 0))) r += y;
        return Value::number(r);
      }
      default:
        break;
    }
  }
  Type ta = a.type(), tb = b.type();
  constexpr size_t kMaxSize = size_t{1} << 27;  // a script that builds more is runaway
  if (op == Op::Add && ta == Type::String && tb == Type::String) {
    if (a.as<StringObj>()->text.size() + b.as<StringObj>()->text.size() > kMaxSize)
      m.fail(pos, "string too large");
    return make_string(a.as<StringObj>()->text + b.as<StringObj>()->text);
  }
  if (op == Op::Add && ta == Type::List && tb == Type::List) {
    if (a.as<ListObj>()->items.size() + b.as<ListObj>()->items.size() > kMaxSize)
      m.fail(pos, "list too large");
    std::vector<Value> items = a.as<ListObj>()->items;
    const auto& more = b.as<ListObj>()->items;
    items.insert(items.end(), more.begin(), more.end());
    return make_list(std::move(items));
  }
  if (op == Op::Mul && (ta == Type::String || ta == Type::List) && tb == Type::Int) {
    int64_t n = b.as_int();
    if (n < 0) m.fail(pos, "cannot repeat a negative number of times");
    size_t unit =
        ta == Type::String ? a.as<StringObj>()->text.size() : a.as<ListObj>()->items.size();
    if (unit > 0 && static_cast<uint64_t>(n) > (uint64_t{1} << 28) / unit)
      m.fail(pos, "repetition too large");
    if (ta == Type::String) {
      std::string out;
      for (int64_t i = 0; i < n; ++i) out += a.as<StringObj>()->text;
      return make_string(std::move(out));
    }
    std::vector<Value> items;
    for (int64_t i = 0; i < n; ++i)
      items.insert(items.end(), a.as<ListObj>()->items.begin(), a.as<ListObj>()->items.end());
    return make_list(std::move(items));
  }
  if (ta == Type::Native || tb == Type::Native) {
    Value out;
    char c = op == Op::Sub ? '-' : op == Op::Add ? '+' : op == Op::Mul ? '*' : '/';
    try {
      if (ta == Type::Native && a.as<NativeObject>()->binary(m.in, c, b, out)) return out;
    } catch (const Error& e) {
      m.fail(pos, e);
    }
  }
  operand_error(m, pos, op, a, b);
}

Value set_operation(Machine& m, SourcePos pos, Op op, const Value& a, const Value& b) {
  char c = op == Op::Union ? '|' : '&';
  if (a.type() == Type::Native) {
    Value out;
    try {
      if (a.as<NativeObject>()->binary(m.in, c, b, out)) return out;
    } catch (const Error& e) {
      m.fail(pos, e);
    }
  }
  if (a.is_bool() && b.is_bool())
    m.fail(pos, std::string("'") + c + "' is for designs; for bools use '" +
                    (op == Op::Union ? "or" : "and") + "'");
  operand_error(m, pos, op, a, b);
}

// The index of `key` into a sequence of `size`, negative counting from the end.
size_t sequence_index(Machine& m, SourcePos pos, const Value& key, size_t size, const char* what) {
  if (!key.is_int())
    m.fail(pos, std::string(what) + " index must be an int, got " + type_name(key));
  int64_t i = key.as_int();
  int64_t n = static_cast<int64_t>(size);
  if (i < 0) i += n;
  if (i < 0 || i >= n)
    m.fail(pos, std::string(what) + " index " + std::to_string(key.as_int()) +
                    " out of range (size " + std::to_string(size) + ")");
  return static_cast<size_t>(i);
}

// The fields a value has, for suggestions.
std::vector<std::string> field_names(const Value& object) {
  std::vector<std::string> names;
  if (object.type() == Type::Record)
    for (auto& f : object.as<RecordObj>()->fields) names.push_back(f.first);
  else if (object.type() == Type::Native)
    names = object.as<NativeObject>()->field_names();
  return names;
}

Value field_of(Machine& m, SourcePos pos, const Value& object, const std::string& name,
               bool* found) {
  if (object.type() == Type::Record) {
    if (const Value* v = object.as<RecordObj>()->find(name)) {
      if (found) *found = true;
      return *v;
    }
  } else if (object.type() == Type::Native) {
    Value out;
    bool has = false;
    try {
      has = object.as<NativeObject>()->get_field(name, out);
    } catch (const Error& e) {
      m.fail(pos, e);  // a stage that failed
    }
    if (has) {
      if (found) *found = true;
      return out;
    }
  }
  if (found) {
    *found = false;
    return Value();
  }
  m.fail(pos,
         type_name(object) + " has no field '" + name + "'" + suggest(name, field_names(object)));
}

// Evaluates arguments: positional ones pushed onto the stack (so that calls made while
// evaluating later arguments build their frames above them), keywords into `keywords`.
size_t push_arguments(Machine& m, const Arguments& args,
                      std::vector<std::pair<std::string, Value>>& keywords) {
  for (const NodePtr& a : args.positional) {
    Value v = a->eval(m);
    if (m.sp + 1 >= m.stack.get() + m.capacity) m.fail(a->pos, "stack overflow");
    *m.sp++ = std::move(v);
  }
  for (size_t i = 0; i < args.keyword_names.size(); ++i)
    keywords.emplace_back(args.keyword_names[i], args.keyword_values[i]->eval(m));
  return args.positional.size();
}

// Pops pushed arguments again if evaluating a later one throws or returns early.
struct ArgumentGuard {
  explicit ArgumentGuard(Machine& m) : m(m), base(m.sp) {}
  ~ArgumentGuard() {
    if (!armed) return;
    while (m.sp > base) *--m.sp = Value();
  }
  Machine& m;
  Value* base;
  bool armed = true;
};

}  // namespace

Value Literal::eval(Machine&) const { return value; }

Value Interpolation::eval(Machine& m) const {
  std::string out;
  for (const NodePtr& part : parts) {
    Value v = part->eval(m);
    if (pending(m)) return Value();
    if (v.type() == Type::String)
      out += v.as<StringObj>()->text;  // the common cases, fast
    else if (v.is_int())
      out += std::to_string(v.as_int());
    else
      out += str(v);
    if (out.size() > (size_t{1} << 27)) m.fail(pos, "string too large");
  }
  return make_string(std::move(out));
}

Value LocalRef::eval(Machine& m) const {
  const Value& v = m.fp[decl->slot];
  if (decl->captured) return v.as<CellObj>()->value;
  return v;
}

Value UpvalueRef::eval(Machine& m) const { return m.closure->captures[index].as<CellObj>()->value; }

Value GlobalRef::eval(Machine& m) const {
  const Global& g = m.module->globals[slot];
  if (!g.defined) m.fail(pos, "'" + name + "' is used before its definition ran");
  return g.value;
}

Value Assign::eval(Machine& m) const {
  Value v = value->eval(m);
  if (pending(m)) return Value();
  if (auto* l = dynamic_cast<const LocalRef*>(target.get())) {
    Value& slot = m.fp[l->decl->slot];
    if (l->decl->captured)
      slot.as<CellObj>()->value = std::move(v);
    else
      slot = std::move(v);
  } else if (auto* u = dynamic_cast<const UpvalueRef*>(target.get())) {
    m.closure->captures[u->index].as<CellObj>()->value = std::move(v);
  } else {
    auto* g = static_cast<const GlobalRef*>(target.get());
    Global& global = m.module->globals[g->slot];
    if (!global.defined) m.fail(pos, "cannot assign to '" + g->name + "': it is not defined");
    if (!global.is_mutable)
      m.fail(target->pos,
             "cannot assign to '" + g->name + "': it was declared with " +
                 (global.builtin ? "the builtins" : "'let' (use 'var' to make it mutable)"));
    global.value = std::move(v);
  }
  return Value();
}

Value SetIndex::eval(Machine& m) const {
  Value obj = object->eval(m);
  Value k = key->eval(m);
  Value v = value->eval(m);
  if (pending(m)) return Value();
  if (obj.type() == Type::List) {
    auto& items = obj.as<ListObj>()->items;
    items[sequence_index(m, key->pos, k, items.size(), "list")] = std::move(v);
  } else if (obj.type() == Type::Record) {
    if (k.type() != Type::String)
      m.fail(key->pos, "a record's keys are strings, got " + type_name(k));
    obj.as<RecordObj>()->set(k.as<StringObj>()->text, std::move(v));
  } else {
    m.fail(pos, "cannot assign into " + type_name(obj) + " by index");
  }
  return Value();
}

Value SetField::eval(Machine& m) const {
  Value obj = object->eval(m);
  Value v = value->eval(m);
  if (pending(m)) return Value();
  if (obj.type() != Type::Record)
    m.fail(pos, "cannot set field '" + name + "' of " + type_name(obj));
  obj.as<RecordObj>()->set(name, std::move(v));
  return Value();
}

Value Unary::eval(Machine& m) const {
  Value v = operand->eval(m);
  if (pending(m)) return Value();
  if (op == Op::Not) return Value::boolean(!truth(m, v, pos, "the operand of 'not'"));
  if (v.is_int()) {
    if (v.as_int() == INT64_MIN) m.fail(pos, "integer overflow");
    return Value::integer(-v.as_int());
  }
  if (v.is_float()) return Value::number(-v.as_float());
  m.fail(pos, "cannot negate " + type_name(v));
}

Value Binary::eval(Machine& m) const {
  Value a = left->eval(m);
  if (pending(m)) return Value();
  Value b = right->eval(m);
  if (pending(m)) return Value();
  // The hot path: small-int arithmetic and comparison.
  if (a.is_int() && b.is_int()) {
    int64_t x = a.as_int(), y = b.as_int(), r;
    switch (op) {
      case Op::Add:
        if (!__builtin_add_overflow(x, y, &r)) return Value::integer(r);
        break;
      case Op::Sub:
        if (!__builtin_sub_overflow(x, y, &r)) return Value::integer(r);
        break;
      case Op::Lt:
        return Value::boolean(x < y);
      case Op::Le:
        return Value::boolean(x <= y);
      case Op::Gt:
        return Value::boolean(x > y);
      case Op::Ge:
        return Value::boolean(x >= y);
      case Op::Eq:
        return Value::boolean(x == y);
      case Op::Ne:
        return Value::boolean(x != y);
      default:
        break;
    }
  }
  switch (op) {
    case Op::Add:
    case Op::Sub:
    case Op::Mul:
    case Op::Div:
    case Op::FloorDiv:
    case Op::Mod:
      return arithmetic(m, pos, op, a, b);
    case Op::Eq:
    case Op::Ne: {
      bool eq;
      try {
        eq = values_equal(a, b);
      } catch (const Error& e) {
        m.fail(pos, e);
      }
      return Value::boolean(op == Op::Eq ? eq : !eq);
    }
    case Op::Lt:
      return Value::boolean(compare_values(m, pos, op, a, b) < 0);
    case Op::Le:
      return Value::boolean(compare_values(m, pos, op, a, b) <= 0);
    case Op::Gt:
      return Value::boolean(compare_values(m, pos, op, a, b) > 0);
    case Op::Ge:
      return Value::boolean(compare_values(m, pos, op, a, b) >= 0);
    case Op::In:
      return Value::boolean(contains(m, pos, a, b));
    case Op::NotIn:
      return Value::boolean(!contains(m, pos, a, b));
    case Op::Range:
      if (!a.is_int() || !b.is_int())
        m.fail(pos, "a range needs int bounds, got " + type_name(a) + " and " + type_name(b));
      return make_range(a.as_int(), b.as_int());
    case Op::Union:
    case Op::Intersect:
      return set_operation(m, pos, op, a, b);
    default:
      break;
  }
  operand_error(m, pos, op, a, b);
}

Value Logical::eval(Machine& m) const {
  Value a = left->eval(m);
  if (pending(m)) return Value();
  bool x = truth(m, a, left->pos, is_and ? "the left side of 'and'" : "the left side of 'or'");
  if (is_and ? !x : x) return Value::boolean(x);
  Value b = right->eval(m);
  if (pending(m)) return Value();
  return Value::boolean(
      truth(m, b, right->pos, is_and ? "the right side of 'and'" : "the right side of 'or'"));
}

Value Call::eval(Machine& m) const {
  Value f = callee->eval(m);
  if (pending(m)) return Value();
  std::vector<std::pair<std::string, Value>> keywords;
  ArgumentGuard guard(m);
  size_t n = push_arguments(m, args, keywords);
  if (pending(m)) return Value();
  guard.armed = false;
  return m.call(f, n, keywords, pos);
}

Value MethodCall::eval(Machine& m) const {
  Value obj = object->eval(m);
  if (pending(m)) return Value();
  bool found = false;
  Value f = field_of(m, pos, obj, name, &found);
  std::vector<std::pair<std::string, Value>> keywords;
  ArgumentGuard guard(m);
  size_t n;
  if (found) {
    n = push_arguments(m, args, keywords);
  } else {
    // x.f(y) means f(x, y): look f up in scope.
    auto* g = dynamic_cast<const GlobalRef*>(function.get());
    if (g && !m.module->globals[g->slot].defined) {
      std::vector<std::string> names = field_names(obj);
      for (auto& b : m.in.builtins()) names.push_back(b->name);
      m.fail(pos, type_name(obj) + " has no field '" + name + "' and no function '" + name +
                      "' is defined" + suggest(name, names));
    }
    f = function->eval(m);
    *m.sp++ = obj;
    n = 1 + push_arguments(m, args, keywords);
  }
  if (pending(m)) return Value();
  guard.armed = false;
  return m.call(f, n, keywords, pos);
}

Value Index::eval(Machine& m) const {
  Value obj = object->eval(m);
  if (pending(m)) return Value();
  Value k = key->eval(m);
  if (pending(m)) return Value();
  switch (obj.type()) {
    case Type::List: {
      auto& items = obj.as<ListObj>()->items;
      return items[sequence_index(m, key->pos, k, items.size(), "list")];
    }
    case Type::String: {
      const std::string& s = obj.as<StringObj>()->text;
      size_t at = utf8_offset(s, sequence_index(m, key->pos, k, utf8_length(s), "string"));
      return make_string(s.substr(at, utf8_char_size(s, at)));
    }
    case Type::Range: {
      auto* r = obj.as<RangeObj>();
      return Value::integer(r->lo + static_cast<int64_t>(sequence_index(
                                        m, key->pos, k, static_cast<size_t>(r->size()), "range")));
    }
    case Type::Record: {
      if (k.type() != Type::String)
        m.fail(key->pos, "a record's keys are strings, got " + type_name(k));
      return field_of(m, key->pos, obj, k.as<StringObj>()->text, nullptr);
    }
    case Type::Native: {
      Value out;
      try {
        if (obj.as<NativeObject>()->index(m.in, k, out)) return out;
      } catch (const Error& e) {
        m.fail(key->pos, e);
      }
      break;
    }
    default:
      break;
  }
  m.fail(pos, "cannot index " + type_name(obj));
}

Value Field::eval(Machine& m) const {
  Value obj = object->eval(m);
  if (pending(m)) return Value();
  return field_of(m, pos, obj, name, nullptr);
}

Value ListLiteral::eval(Machine& m) const {
  std::vector<Value> values;
  values.reserve(items.size());
  for (const NodePtr& item : items) {
    values.push_back(item->eval(m));
    if (pending(m)) return Value();
  }
  return make_list(std::move(values));
}

Value RecordLiteral::eval(Machine& m) const {
  Value r = make_record();
  auto* rec = r.as<RecordObj>();
  for (size_t i = 0; i < names.size(); ++i) {
    Value v = values[i]->eval(m);
    if (pending(m)) return Value();
    rec->fields.emplace_back(names[i], std::move(v));
  }
  return r;
}

Value Lambda::eval(Machine& m) const {
  auto* f = new FunctionObj();
  Value result(f);
  f->name = function->name;
  f->decl = function;
  f->module = m.module;
  f->captures.reserve(function->captures.size());
  for (const Capture& c : function->captures)
    f->captures.push_back(c.from_parent_local ? m.fp[c.index] : m.closure->captures[c.index]);
  return result;
}

Value Block::eval(Machine& m) const {
  // The block's value is its last statement's, when that is an expression.
  size_t n = statements.size();
  if (n == 0) return Value();
  for (size_t i = 0; i + 1 < n; ++i) {
    statements[i]->eval(m);
    if (pending(m)) return Value();
  }
  const Node& last = *statements[n - 1];
  Value v = last.eval(m);
  if (pending(m) || !last.is_expression()) return Value();
  return v;
}

Value If::eval(Machine& m) const {
  Value c = condition->eval(m);
  if (pending(m)) return Value();
  if (truth(m, c, condition->pos, "an 'if' condition")) return then_branch->eval(m);
  if (else_branch) return else_branch->eval(m);
  return Value();
}

Value While::eval(Machine& m) const {
  for (;;) {
    m.poll(pos);
    Value c = condition->eval(m);
    if (pending(m)) return Value();
    if (!truth(m, c, condition->pos, "a 'while' condition")) return Value();
    body->eval(m);
    if (m.control == Machine::Control::Break) {
      m.control = Machine::Control::None;
      break;
    }
    if (m.control == Machine::Control::Continue) m.control = Machine::Control::None;
    if (m.control == Machine::Control::Return) break;
  }
  return Value();
}

namespace {

void bind_local(Machine& m, const Decl* d, Value v) {
  if (d->captured)
    m.fp[d->slot] = Value(new CellObj(std::move(v)));  // fresh per binding
  else
    m.fp[d->slot] = std::move(v);
}

// Runs one loop iteration; returns false when the loop must stop.
bool iteration(Machine& m, const For& loop, Value item) {
  m.poll(loop.pos);
  bind_local(m, loop.variable, std::move(item));
  loop.body->eval(m);
  if (m.control == Machine::Control::Break) {
    m.control = Machine::Control::None;
    return false;
  }
  if (m.control == Machine::Control::Continue) m.control = Machine::Control::None;
  return m.control != Machine::Control::Return;
}

}  // namespace

Value For::eval(Machine& m) const {
  Value seq = iterable->eval(m);
  if (pending(m)) return Value();
  switch (seq.type()) {
    case Type::Range: {
      auto* r = seq.as<RangeObj>();
      for (int64_t i = r->lo; i <= r->hi; ++i) {
        if (!iteration(m, *this, Value::integer(i))) break;
        if (i == INT64_MAX) break;
      }
      return Value();
    }
    case Type::List: {
      auto* list = seq.as<ListObj>();
      // Index each time: the body may change the list.
      for (size_t i = 0; i < list->items.size(); ++i)
        if (!iteration(m, *this, list->items[i])) break;
      return Value();
    }
    case Type::String: {
      for (std::string& c : utf8_chars(seq.as<StringObj>()->text))
        if (!iteration(m, *this, make_string(std::move(c)))) break;
      return Value();
    }
    case Type::Record: {
      auto* rec = seq.as<RecordObj>();
      std::vector<std::string> keys;
      for (auto& f : rec->fields) keys.push_back(f.first);
      for (const std::string& k : keys)
        if (!iteration(m, *this, make_string(k))) break;
      return Value();
    }
    case Type::Native: {
      auto* native = seq.as<NativeObject>();
      int64_t n = 0;
      bool has = false;
      try {
        has = native->length(n);
      } catch (const Error& e) {
        m.fail(iterable->pos, e);  // a stage that failed
      }
      if (!has) break;
      for (int64_t i = 0; i < n; ++i) {
        Value item;
        try {
          native->index(m.in, Value::integer(i), item);
        } catch (const Error& e) {
          m.fail(iterable->pos, e);
        }
        if (!iteration(m, *this, std::move(item))) break;
      }
      return Value();
    }
    default:
      break;
  }
  m.fail(iterable->pos, "cannot iterate over " + type_name(seq));
}

Value Let::eval(Machine& m) const {
  Value v = value->eval(m);
  if (pending(m)) return Value();
  if (auto* f = v.type() == Type::Function ? v.as<FunctionObj>() : nullptr)
    if (f->name.empty() && !f->builtin) f->name = decl->name;  // let f = x => ... is named f
  if (decl->global) {
    Global& g = m.module->globals[decl->slot];
    g.value = std::move(v);
    g.defined = true;
    g.is_mutable = decl->is_mutable;
    g.builtin = false;
  } else {
    bind_local(m, decl, std::move(v));
  }
  return Value();
}

Value Return::eval(Machine& m) const {
  Value v = value ? value->eval(m) : Value();
  if (pending(m)) return Value();
  m.returned = std::move(v);
  m.control = Machine::Control::Return;
  return Value();
}

Value Jump::eval(Machine& m) const {
  m.control = is_break ? Machine::Control::Break : Machine::Control::Continue;
  return Value();
}

Value Import::eval(Machine& m) const { return m.import(*this); }

}  // namespace tess::lang
