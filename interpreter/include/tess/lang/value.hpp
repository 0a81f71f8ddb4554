// Values of the tessera language: immediate nil/bool/int/float and reference-counted objects.
// Domain values (spaces, designs, tasks...) are NativeObjects defined outside the interpreter.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace tess::lang {

enum class Type : uint8_t {
  Nil,
  Bool,
  Int,
  Float,
  String,
  List,
  Record,
  Range,
  Function,
  Native,
  Cell
};

class Object;

class Value {
 public:
  Value() : tag_(Tag::Nil) { u_.i = 0; }
  static Value boolean(bool b) {
    Value v;
    v.tag_ = Tag::Bool;
    v.u_.b = b;
    return v;
  }
  static Value integer(int64_t i) {
    Value v;
    v.tag_ = Tag::Int;
    v.u_.i = i;
    return v;
  }
  static Value number(double f) {
    Value v;
    v.tag_ = Tag::Float;
    v.u_.f = f;
    return v;
  }
  // Takes a reference to o (o's count is incremented).
  explicit Value(Object* o);

  Value(const Value& other) : tag_(other.tag_), u_(other.u_) { retain(); }
  Value(Value&& other) noexcept : tag_(other.tag_), u_(other.u_) { other.tag_ = Tag::Nil; }
  Value& operator=(const Value& other) {
    if (this != &other) {
      Value tmp(other);
      swap(tmp);
    }
    return *this;
  }
  Value& operator=(Value&& other) noexcept {
    if (this != &other) {
      Value tmp(std::move(other));
      swap(tmp);
    }
    return *this;
  }
  ~Value() { release(); }
  void swap(Value& other) noexcept {
    std::swap(tag_, other.tag_);
    std::swap(u_, other.u_);
  }

  Type type() const;
  bool is_nil() const { return tag_ == Tag::Nil; }
  bool is_bool() const { return tag_ == Tag::Bool; }
  bool is_int() const { return tag_ == Tag::Int; }
  bool is_float() const { return tag_ == Tag::Float; }
  bool is_number() const { return tag_ == Tag::Int || tag_ == Tag::Float; }
  bool is_object() const { return tag_ == Tag::Obj; }
  bool as_bool() const { return u_.b; }
  int64_t as_int() const { return u_.i; }
  double as_float() const { return u_.f; }
  double as_number() const { return tag_ == Tag::Int ? static_cast<double>(u_.i) : u_.f; }
  Object* as_object() const { return u_.o; }
  template <class T>
  T* as() const {
    return static_cast<T*>(u_.o);
  }

 private:
  enum class Tag : uint8_t { Nil, Bool, Int, Float, Obj };
  void retain() const;
  void release();
  Tag tag_;
  union {
    bool b;
    int64_t i;
    double f;
    Object* o;
  } u_;
};

// Every heap object is reference counted and registered with the thread's Heap, so that cycles
// (a closure that captures itself, a list that holds itself) are freed when the Heap goes.
class Object {
 public:
  explicit Object(Type type);
  virtual ~Object();
  Object(const Object&) = delete;
  Object& operator=(const Object&) = delete;
  Type type() const { return type_; }
  // Drop every Value this object holds (used to break cycles at shutdown).
  virtual void clear_children() {}

  uint32_t refs = 0;

 private:
  friend class Heap;
  Type type_;
  Object* prev_ = nullptr;
  Object* next_ = nullptr;
};

class Heap {
 public:
  Heap();
  ~Heap();  // frees whatever is still alive, cycles included
  static Heap* current();
  size_t live() const { return live_; }
  static size_t objects_alive();  // on this thread, in every heap (for leak tests)

 private:
  friend class Object;
  Heap* previous_;
  Object* head_ = nullptr;
  size_t live_ = 0;
};

inline void Value::retain() const {
  if (tag_ == Tag::Obj) ++u_.o->refs;
}
inline void Value::release() {
  if (tag_ == Tag::Obj && --u_.o->refs == 0) delete u_.o;
}
inline Value::Value(Object* o) : tag_(Tag::Obj) {
  u_.o = o;
  ++o->refs;
}
inline Type Value::type() const {
  switch (tag_) {
    case Tag::Nil:
      return Type::Nil;
    case Tag::Bool:
      return Type::Bool;
    case Tag::Int:
      return Type::Int;
    case Tag::Float:
      return Type::Float;
    case Tag::Obj:
      return u_.o->type();
  }
  return Type::Nil;
}

struct StringObj : Object {
  explicit StringObj(std::string s) : Object(Type::String), text(std::move(s)) {}
  std::string text;
};

struct ListObj : Object {
  ListObj() : Object(Type::List) {}
  explicit ListObj(std::vector<Value> v) : Object(Type::List), items(std::move(v)) {}
  void clear_children() override { items.clear(); }
  std::vector<Value> items;
};

// Fields keep their insertion order (records print as written).
struct RecordObj : Object {
  RecordObj() : Object(Type::Record) {}
  void clear_children() override { fields.clear(); }
  const Value* find(const std::string& name) const;
  Value* find(const std::string& name);
  void set(const std::string& name, Value v);
  std::vector<std::pair<std::string, Value>> fields;
};

struct RangeObj : Object {  // inclusive lo..hi
  RangeObj(int64_t l, int64_t h) : Object(Type::Range), lo(l), hi(h) {}
  int64_t size() const { return hi < lo ? 0 : hi - lo + 1; }
  int64_t lo, hi;
};

struct CellObj : Object {  // a captured variable
  explicit CellObj(Value v) : Object(Type::Cell), value(std::move(v)) {}
  void clear_children() override { value = Value(); }
  Value value;
};

class Interpreter;
struct FunctionDecl;
struct Module;
class CallArgs;

using NativeFn = std::function<Value(Interpreter&, CallArgs&)>;

// A callable: a script closure (decl != nullptr) or a builtin.
struct FunctionObj : Object {
  FunctionObj() : Object(Type::Function) {}
  void clear_children() override { captures.clear(); }
  std::string name;
  const FunctionDecl* decl = nullptr;             // script function
  Module* module = nullptr;                       // whose globals the body sees
  std::vector<Value> captures;                    // CellObj values, in FunctionDecl::captures order
  std::shared_ptr<const struct Builtin> builtin;  // builtin function
};

// Base of the domain values the runtime defines. Hooks return false / nil when unsupported.
class NativeObject : public Object {
 public:
  NativeObject() : Object(Type::Native) {}
  virtual std::string type_name() const = 0;
  virtual std::string repr() const = 0;
  // `x.name`; return false if there is no such field.
  virtual bool get_field(const std::string& name, Value& out) const;
  virtual std::vector<std::string> field_names() const { return {}; }
  // len(x), x[i], for e in x.
  virtual bool length(int64_t& out) const;
  virtual bool index(Interpreter& in, const Value& key, Value& out) const;
  // `a op b` for op in | & - ==; return false if unsupported for these operands.
  virtual bool binary(Interpreter& in, char op, const Value& other, Value& out) const;
  virtual bool contains(Interpreter& in, const Value& item, bool& out) const;
  virtual bool equals(const NativeObject& other) const { return this == &other; }
};

// A value still being made elsewhere (a stage running in a worker process). Reading it in any
// way (a field, print, a comparison, an argument of a builtin that does not take it as it is)
// waits for it: resolve() gives the value, or throws Error saying why it could not be made.
class Deferred : public NativeObject {
 public:
  virtual Value resolve() const = 0;
  std::string type_name() const override;
  std::string repr() const override;
  bool get_field(const std::string& name, Value& out) const override;
  std::vector<std::string> field_names() const override;
  bool length(int64_t& out) const override;
  bool index(Interpreter& in, const Value& key, Value& out) const override;
  bool binary(Interpreter& in, char op, const Value& other, Value& out) const override;
  bool contains(Interpreter& in, const Value& item, bool& out) const override;
  bool equals(const NativeObject& other) const override;
};

// v itself, or the value a Deferred v resolves to (waiting for it).
Value settle(const Value& v);

// Construction helpers.
Value make_string(std::string s);
Value make_list(std::vector<Value> items = {});
Value make_record();
Value make_range(int64_t lo, int64_t hi);
template <class T, class... Args>
Value make_native(Args&&... args) {
  return Value(new T(std::forward<Args>(args)...));
}

// Printing: str() is what print shows (strings bare); repr() quotes strings.
std::string type_name(const Value& v);
std::string str(const Value& v);
std::string repr(const Value& v);
std::string format_float(double f);
bool values_equal(const Value& a, const Value& b);

// Strings hold UTF-8 text and count in characters (code points): len, s[i], slice, list and
// `for` never split one. A byte that does not start a valid sequence is a character of its own.
size_t utf8_char_size(const std::string& s, size_t at);  // bytes of the character at byte `at`
size_t utf8_length(const std::string& s);
size_t utf8_offset(const std::string& s, size_t chars);  // byte where character `chars` starts
std::vector<std::string> utf8_chars(const std::string& s);

}  // namespace tess::lang
