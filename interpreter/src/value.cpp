// Object lifetime (reference counts plus a per-thread heap that frees cycles) and printing.
#include "tess/lang/value.hpp"

#include <charconv>
#include <cmath>

#include "tess/lang/interpreter.hpp"

namespace tess::lang {

namespace {
thread_local Heap* current_heap = nullptr;
thread_local size_t alive = 0;
}  // namespace

size_t Heap::objects_alive() { return alive; }

Heap::Heap() : previous_(current_heap) { current_heap = this; }

Heap::~Heap() {
  // Whatever is still alive is held only by cycles (or leaked by a native). Pin everything so
  // that clearing children deletes nothing, clear, then delete the lot.
  for (Object* o = head_; o; o = o->next_) ++o->refs;
  for (Object* o = head_; o; o = o->next_) o->clear_children();
  while (head_) delete head_;
  current_heap = previous_;
}

Heap* Heap::current() { return current_heap; }

Object::Object(Type type) : type_(type) {
  ++alive;
  if (Heap* h = current_heap) {
    next_ = h->head_;
    if (next_) next_->prev_ = this;
    h->head_ = this;
    ++h->live_;
  }
}

Object::~Object() {
  --alive;
  if (Heap* h = current_heap) {
    if (prev_)
      prev_->next_ = next_;
    else if (h->head_ == this)
      h->head_ = next_;
    else
      return;  // not registered with this heap
    if (next_) next_->prev_ = prev_;
    --h->live_;
  }
}

const Value* RecordObj::find(const std::string& name) const {
  for (const auto& f : fields)
    if (f.first == name) return &f.second;
  return nullptr;
}

Value* RecordObj::find(const std::string& name) {
  for (auto& f : fields)
    if (f.first == name) return &f.second;
  return nullptr;
}

void RecordObj::set(const std::string& name, Value v) {
  if (Value* slot = find(name))
    *slot = std::move(v);
  else
    fields.emplace_back(name, std::move(v));
}

bool NativeObject::get_field(const std::string&, Value&) const { return false; }
bool NativeObject::length(int64_t&) const { return false; }
bool NativeObject::index(Interpreter&, const Value&, Value&) const { return false; }
bool NativeObject::binary(Interpreter&, char, const Value&, Value&) const { return false; }
bool NativeObject::contains(Interpreter&, const Value&, bool&) const { return false; }

namespace {
const NativeObject* resolved_native(const Deferred& d, Value& keep) {
  keep = d.resolve();
  return keep.type() == Type::Native ? keep.as<NativeObject>() : nullptr;
}
}  // namespace

std::string Deferred::type_name() const { return lang::type_name(resolve()); }
std::string Deferred::repr() const { return lang::repr(resolve()); }
bool Deferred::get_field(const std::string& name, Value& out) const {
  Value v;
  const NativeObject* n = resolved_native(*this, v);
  return n && n->get_field(name, out);
}
std::vector<std::string> Deferred::field_names() const {
  Value v;
  const NativeObject* n = resolved_native(*this, v);
  return n ? n->field_names() : std::vector<std::string>{};
}
bool Deferred::length(int64_t& out) const {
  Value v;
  const NativeObject* n = resolved_native(*this, v);
  return n && n->length(out);
}
bool Deferred::index(Interpreter& in, const Value& key, Value& out) const {
  Value v;
  const NativeObject* n = resolved_native(*this, v);
  return n && n->index(in, key, out);
}
bool Deferred::binary(Interpreter& in, char op, const Value& other, Value& out) const {
  Value v;
  const NativeObject* n = resolved_native(*this, v);
  return n && n->binary(in, op, settle(other), out);
}
bool Deferred::contains(Interpreter& in, const Value& item, bool& out) const {
  Value v;
  const NativeObject* n = resolved_native(*this, v);
  return n && n->contains(in, item, out);
}
bool Deferred::equals(const NativeObject& other) const {
  Value v;
  const NativeObject* n = resolved_native(*this, v);
  return n && n->equals(other);
}

Value settle(const Value& v) {
  if (v.type() != Type::Native) return v;
  if (const auto* d = dynamic_cast<const Deferred*>(v.as<NativeObject>())) return d->resolve();
  return v;
}

Value make_string(std::string s) { return Value(new StringObj(std::move(s))); }
Value make_list(std::vector<Value> items) { return Value(new ListObj(std::move(items))); }
Value make_record() { return Value(new RecordObj()); }
Value make_range(int64_t lo, int64_t hi) { return Value(new RangeObj(lo, hi)); }

std::string type_name(const Value& v) {
  switch (v.type()) {
    case Type::Nil:
      return "nil";
    case Type::Bool:
      return "bool";
    case Type::Int:
      return "int";
    case Type::Float:
      return "float";
    case Type::String:
      return "string";
    case Type::List:
      return "list";
    case Type::Record:
      return "record";
    case Type::Range:
      return "range";
    case Type::Function:
      return "function";
    case Type::Native:
      return v.as<NativeObject>()->type_name();
    case Type::Cell:
      return "cell";
  }
  return "?";
}

std::string format_float(double f) {
  if (std::isnan(f)) return "nan";
  if (std::isinf(f)) return f > 0 ? "inf" : "-inf";
  char buf[64];
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, f);
  std::string s(buf, end);
  if (s.find_first_of(".en") == std::string::npos) s += ".0";
  return s;
}

namespace {

std::string quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      case '\r':
        out += "\\r";
        break;
      case '$':
        out += "\\$";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          snprintf(buf, sizeof buf, "\\x%02x", static_cast<unsigned char>(c));
          out += buf;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

// Printing nests; a list that contains itself prints "[...]" at the second visit.
std::string show(const Value& v, bool top, std::vector<const Object*>& visiting) {
  switch (v.type()) {
    case Type::Nil:
      return "nil";
    case Type::Bool:
      return v.as_bool() ? "true" : "false";
    case Type::Int:
      return std::to_string(v.as_int());
    case Type::Float:
      return format_float(v.as_float());
    case Type::String:
      return top ? v.as<StringObj>()->text : quote(v.as<StringObj>()->text);
    case Type::Range: {
      auto* r = v.as<RangeObj>();
      return std::to_string(r->lo) + ".." + std::to_string(r->hi);
    }
    case Type::Function: {
      auto* f = v.as<FunctionObj>();
      if (f->builtin) return "<builtin " + f->name + ">";
      return f->name.empty() ? "<fn>" : "<fn " + f->name + ">";
    }
    case Type::Native:
      return v.as<NativeObject>()->repr();
    case Type::Cell:
      return "<cell>";
    case Type::List:
    case Type::Record:
      break;
  }
  const Object* o = v.as_object();
  for (const Object* seen : visiting)
    if (seen == o) return v.type() == Type::List ? "[...]" : "{...}";
  visiting.push_back(o);
  std::string out;
  if (v.type() == Type::List) {
    out = "[";
    const auto& items = v.as<ListObj>()->items;
    for (size_t i = 0; i < items.size(); ++i) {
      if (i) out += ", ";
      out += show(items[i], false, visiting);
    }
    out += "]";
  } else {
    out = "{";
    const auto& fields = v.as<RecordObj>()->fields;
    for (size_t i = 0; i < fields.size(); ++i) {
      if (i) out += ", ";
      out += fields[i].first + ": " + show(fields[i].second, false, visiting);
    }
    out += "}";
  }
  visiting.pop_back();
  return out;
}

bool equal(const Value& a, const Value& b, int depth) {
  if (depth > 200) throw Error("cannot compare: values nested too deeply (or cyclic)");
  if (a.is_number() && b.is_number()) {
    if (a.is_int() && b.is_int()) return a.as_int() == b.as_int();
    return a.as_number() == b.as_number();
  }
  if (a.type() != b.type()) return false;
  switch (a.type()) {
    case Type::Nil:
      return true;
    case Type::Bool:
      return a.as_bool() == b.as_bool();
    case Type::String:
      return a.as<StringObj>()->text == b.as<StringObj>()->text;
    case Type::Range:
      return a.as<RangeObj>()->lo == b.as<RangeObj>()->lo &&
             a.as<RangeObj>()->hi == b.as<RangeObj>()->hi;
    case Type::List: {
      const auto& x = a.as<ListObj>()->items;
      const auto& y = b.as<ListObj>()->items;
      if (x.size() != y.size()) return false;
      for (size_t i = 0; i < x.size(); ++i)
        if (!equal(x[i], y[i], depth + 1)) return false;
      return true;
    }
    case Type::Record: {
      const auto& x = a.as<RecordObj>()->fields;
      const auto* yr = b.as<RecordObj>();
      if (x.size() != yr->fields.size()) return false;
      for (const auto& f : x) {
        const Value* other = yr->find(f.first);
        if (!other || !equal(f.second, *other, depth + 1)) return false;
      }
      return true;
    }
    case Type::Native: {
      const Value x = settle(a), y = settle(b);
      if (x.type() != Type::Native || y.type() != Type::Native) return equal(x, y, depth + 1);
      return x.as<NativeObject>()->equals(*y.as<NativeObject>());
    }
    default:
      return a.as_object() == b.as_object();
  }
}

}  // namespace

std::string str(const Value& v) {
  std::vector<const Object*> visiting;
  return show(v, true, visiting);
}

std::string repr(const Value& v) {
  std::vector<const Object*> visiting;
  return show(v, false, visiting);
}

bool values_equal(const Value& a, const Value& b) { return equal(a, b, 0); }

size_t utf8_char_size(const std::string& s, size_t at) {
  auto lead = static_cast<unsigned char>(s[at]);
  size_t n = lead < 0x80                    ? 1
             : lead >= 0xC2 && lead <= 0xDF ? 2
             : lead >= 0xE0 && lead <= 0xEF ? 3
             : lead >= 0xF0 && lead <= 0xF4 ? 4
                                            : 1;
  if (at + n > s.size()) return 1;
  for (size_t i = 1; i < n; ++i)
    if ((static_cast<unsigned char>(s[at + i]) & 0xC0) != 0x80) return 1;
  return n;
}

size_t utf8_length(const std::string& s) {
  size_t n = 0;
  for (size_t at = 0; at < s.size(); at += utf8_char_size(s, at)) ++n;
  return n;
}

size_t utf8_offset(const std::string& s, size_t chars) {
  size_t at = 0;
  for (; at < s.size() && chars > 0; --chars) at += utf8_char_size(s, at);
  return at;
}

std::vector<std::string> utf8_chars(const std::string& s) {
  std::vector<std::string> out;
  for (size_t at = 0, n; at < s.size(); at += n) {
    n = utf8_char_size(s, at);
    out.push_back(s.substr(at, n));
  }
  return out;
}

}  // namespace tess::lang
