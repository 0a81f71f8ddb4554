// The core builtins: values and conversion, lists, records, strings, math, files, checks.
// Each carries the signature and one-line doc that `:help` and docs/language.md show.
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>

#include "tess/base/atomic_file.hpp"
#include "tess/lang/interpreter.hpp"

namespace tess::lang {

namespace {

void def(Interpreter& in, const char* group, const char* signature, const char* doc, NativeFn fn) {
  in.define(group, signature, doc, std::move(fn));
}

std::vector<std::string> split_on(const std::string& s, const std::string& sep) {
  std::vector<std::string> out;
  size_t start = 0, at;
  while ((at = s.find(sep, start)) != std::string::npos) {
    out.push_back(s.substr(start, at - start));
    start = at + sep.size();
  }
  out.push_back(s.substr(start));
  return out;
}

std::string trim_blanks(const std::string& s) {
  size_t b = s.find_first_not_of(" \t\r\n"), e = s.find_last_not_of(" \t\r\n");
  return b == std::string::npos ? "" : s.substr(b, e - b + 1);
}

// A --set value read as the type of `like` (int, float, bool; anything else is a string), or
// nothing when it is not one.
std::optional<Value> parse_param(const std::string& text, const Value& like) {
  size_t used = 0;
  try {
    if (like.is_int()) {
      const int64_t v = std::stoll(text, &used);
      return used == text.size() ? std::optional<Value>(Value::integer(v)) : std::nullopt;
    }
    if (like.type() == Type::Float) {
      const double v = std::stod(text, &used);
      return used == text.size() ? std::optional<Value>(Value::number(v)) : std::nullopt;
    }
  } catch (const std::logic_error&) {  // no number at all, or out of range
    return std::nullopt;
  }
  if (like.type() == Type::Bool) {
    if (text != "true" && text != "false") return std::nullopt;
    return Value::boolean(text == "true");
  }
  return make_string(text);
}

const char* param_kind(const Value& like) {
  return like.is_int() ? "an int" : like.type() == Type::Float ? "a number" : "true or false";
}

// A list item whose type the default does not say: an int, else a number, else a string.
Value guess_param(const std::string& text) {
  for (const Value& like : {Value::integer(0), Value::number(0.0)})
    if (std::optional<Value> v = parse_param(text, like)) return *v;
  return make_string(text);
}

std::vector<Value> as_sequence(Interpreter& in, const CallArgs& a, size_t i,
                               std::string_view name) {
  const Value& v = a.get(i, name);
  switch (v.type()) {
    case Type::List:
      return v.as<ListObj>()->items;
    case Type::Range: {
      auto* r = v.as<RangeObj>();
      if (r->size() > (int64_t{1} << 26)) throw Error(a.function() + "(): range too large");
      std::vector<Value> out;
      for (int64_t k = r->lo; k <= r->hi; ++k) out.push_back(Value::integer(k));
      return out;
    }
    case Type::String: {
      std::vector<Value> out;
      for (std::string& c : utf8_chars(v.as<StringObj>()->text))
        out.push_back(make_string(std::move(c)));
      return out;
    }
    case Type::Native: {
      int64_t n = 0;
      auto* native = v.as<NativeObject>();
      if (!native->length(n)) break;
      std::vector<Value> out;
      for (int64_t k = 0; k < n; ++k) {
        Value item;
        native->index(in, Value::integer(k), item);
        out.push_back(item);
      }
      return out;
    }
    default:
      break;
  }
  a.type_error(name, "a list, range, string or design", v);
}

// The order of sort, min and max: numbers, strings, and lists of them lexicographically. nan
// has no place in it, so meeting one is an error wherever it sits (as `nan < 1` is).
int order(const Value& a, const Value& b, const std::string& fn, int depth = 0) {
  if (depth > 200) throw Error(fn + "(): cannot order: values nested too deeply (or cyclic)");
  if (a.is_number() && b.is_number()) {
    if (a.is_int() && b.is_int()) return a.as_int() < b.as_int() ? -1 : a.as_int() > b.as_int();
    double x = a.as_number(), y = b.as_number();
    if (std::isnan(x) || std::isnan(y)) throw Error(fn + "(): cannot order nan");
    return x < y ? -1 : x > y;
  }
  if (a.type() == Type::String && b.type() == Type::String)
    return a.as<StringObj>()->text.compare(b.as<StringObj>()->text);
  if (a.type() == Type::List && b.type() == Type::List) {
    const auto& x = a.as<ListObj>()->items;
    const auto& y = b.as<ListObj>()->items;
    for (size_t i = 0; i < x.size() && i < y.size(); ++i)
      if (int c = order(x[i], y[i], fn, depth + 1)) return c;
    return x.size() < y.size() ? -1 : x.size() > y.size();
  }
  throw Error(fn + "(): cannot order " + type_name(a) + " and " + type_name(b));
}

double number_arg(const CallArgs& a, size_t i) { return a.get_number(i, "x"); }

Value math1(const CallArgs& a, double (*f)(double), const char* domain_error) {
  a.expect_count(1, 1);
  double x = number_arg(a, 0);
  double y = f(x);
  if (std::isnan(y) && !std::isnan(x)) throw Error(a.function() + "(): " + domain_error);
  return Value::number(y);
}

int64_t to_int(const CallArgs& a, double d) {
  if (!std::isfinite(d) || d >= 9.2233720368547758e18 || d < -9.2233720368547758e18)
    throw Error(a.function() + "(): " + format_float(d) + " does not fit in an int");
  return static_cast<int64_t>(d);
}

std::string atomic_write(const std::string& path, const std::string& text) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw Error("write(): '" + path + "' is a directory");
  try {
    base::write_file_atomic(path, text);
  } catch (const base::AtomicWriteError& e) {
    using Step = base::AtomicWriteError::Step;
    if (e.step == Step::create) throw Error("write(): cannot create '" + path + "'");
    if (e.step == Step::write) throw Error("write(): failed writing '" + path + "'");
    throw Error("write(): cannot rename into '" + path + "': " + e.reason);
  }
  return path;
}

void define_values(Interpreter& in) {
  def(in, "core", "print(values...)", "Prints the values separated by spaces, then a newline.",
      [](Interpreter& in, CallArgs& a) {
        std::string line;
        for (size_t i = 0; i < a.size(); ++i) {
          if (i) line += ' ';
          line += str(a[i]);
        }
        in.out() << line << '\n';
        return Value();
      });
  def(in, "core", "str(x)", "The text of a value, as print shows it.",
      [](Interpreter&, CallArgs& a) {
        a.expect_count(1, 1);
        return make_string(str(a[0]));
      });
  def(in, "core", "repr(x)", "The text of a value with strings quoted, as the REPL shows it.",
      [](Interpreter&, CallArgs& a) {
        a.expect_count(1, 1);
        return make_string(repr(a[0]));
      });
  def(in, "core", "type(x)", "The name of a value's type: \"int\", \"list\", \"design\"...",
      [](Interpreter&, CallArgs& a) {
        a.expect_count(1, 1);
        return make_string(type_name(a[0]));
      });
  def(in, "core", "int(x)", "An int from a number (truncating), bool or numeric string.",
      [](Interpreter&, CallArgs& a) {
        a.expect_count(1, 1);
        const Value& v = a[0];
        if (v.is_int()) return v;
        if (v.is_float()) return Value::integer(to_int(a, v.as_float()));
        if (v.is_bool()) return Value::integer(v.as_bool());
        if (v.type() == Type::String) {
          const std::string& s = v.as<StringObj>()->text;
          char* end = nullptr;
          errno = 0;
          long long n = std::strtoll(s.c_str(), &end, 10);
          if (s.empty() || *end != '\0' || errno)
            throw Error("int(): not an integer: \"" + s + "\"");
          return Value::integer(n);
        }
        a.type_error("x", "a number, bool or string", v);
      });
  def(in, "core", "float(x)", "A float from a number or numeric string.",
      [](Interpreter&, CallArgs& a) {
        a.expect_count(1, 1);
        const Value& v = a[0];
        if (v.is_number()) return Value::number(v.as_number());
        if (v.type() == Type::String) {
          const std::string& s = v.as<StringObj>()->text;
          char* end = nullptr;
          double d = std::strtod(s.c_str(), &end);
          if (s.empty() || *end != '\0') throw Error("float(): not a number: \"" + s + "\"");
          return Value::number(d);
        }
        a.type_error("x", "a number or string", v);
      });
  def(in, "core", "len(x)", "The number of items of a list, string, record, range or design.",
      [](Interpreter&, CallArgs& a) {
        a.expect_count(1, 1);
        const Value& v = a[0];
        switch (v.type()) {
          case Type::List:
            return Value::integer(static_cast<int64_t>(v.as<ListObj>()->items.size()));
          case Type::String:
            return Value::integer(static_cast<int64_t>(utf8_length(v.as<StringObj>()->text)));
          case Type::Record:
            return Value::integer(static_cast<int64_t>(v.as<RecordObj>()->fields.size()));
          case Type::Range:
            return Value::integer(v.as<RangeObj>()->size());
          case Type::Native: {
            int64_t n;
            if (v.as<NativeObject>()->length(n)) return Value::integer(n);
            break;
          }
          default:
            break;
        }
        a.type_error("x", "a list, string, record, range or design", v);
      });
  def(in, "core", "assert(condition, message: \"assertion failed\")",
      "Stops the script with the message unless the condition is true.",
      [](Interpreter&, CallArgs& a) {
        a.expect_count(1, 2);
        if (!a[0].is_bool()) a.type_error("condition", "a bool", a[0]);
        if (!a[0].as_bool()) throw Error(a.get_string(1, "message", "assertion failed"));
        return Value();
      });
  def(in, "core", "error(message)", "Stops the script with an error carrying the message.",
      [](Interpreter&, CallArgs& a) -> Value {
        a.expect_count(1, 1);
        throw Error(str(a[0]));
      });
  def(in, "core", "seed()", "The script's seed (tessera run --seed N; 0 by default).",
      [](Interpreter& in, CallArgs& a) {
        a.expect_count(0, 0);
        return Value::integer(in.options().seed);
      });
  def(in, "core", "clock()", "Seconds on a monotonic clock, for timing (not deterministic).",
      [](Interpreter&, CallArgs& a) {
        a.expect_count(0, 0);
        auto t = std::chrono::steady_clock::now().time_since_epoch();
        return Value::number(std::chrono::duration<double>(t).count());
      });
}

void define_lists(Interpreter& in) {
  def(in, "lists", "list(xs)", "A new list of the items of a list, range, string or design.",
      [](Interpreter& in, CallArgs& a) {
        a.expect_count(1, 1);
        return make_list(as_sequence(in, a, 0, "xs"));
      });
  def(in, "lists", "push(list, x)", "Appends x to the list (changing it); returns the list.",
      [](Interpreter&, CallArgs& a) {
        a.expect_count(2, 2);
        a.get_list(0, "list")->items.push_back(a[1]);
        return a[0];
      });
  def(in, "lists", "pop(list)", "Removes and returns the list's last item.",
      [](Interpreter&, CallArgs& a) {
        a.expect_count(1, 1);
        auto& items = a.get_list(0, "list")->items;
        if (items.empty()) throw Error("pop(): the list is empty");
        Value v = items.back();
        items.pop_back();
        return v;
      });
  def(in, "lists", "insert(list, i, x)", "Inserts x before index i (changing the list).",
      [](Interpreter&, CallArgs& a) {
        a.expect_count(3, 3);
        auto& items = a.get_list(0, "list")->items;
        int64_t i = a.get_int(1, "i");
        int64_t n = static_cast<int64_t>(items.size());
        if (i < 0) i += n;
        if (i < 0 || i > n)
          throw Error("insert(): index " + std::to_string(a[1].as_int()) + " out of range");
        items.insert(items.begin() + i, a[2]);
        return a[0];
      });
  def(in, "lists", "remove(list, i)", "Removes and returns the item at index i.",
      [](Interpreter&, CallArgs& a) {
        a.expect_count(2, 2);
        auto& items = a.get_list(0, "list")->items;
        int64_t i = a.get_int(1, "i");
        int64_t n = static_cast<int64_t>(items.size());
        if (i < 0) i += n;
        if (i < 0 || i >= n)
          throw Error("remove(): index " + std::to_string(a[1].as_int()) + " out of range");
        Value v = items[i];
        items.erase(items.begin() + i);
        return v;
      });
  def(in, "lists", "slice(xs, start, end: nil)",
      "Items start..end-1 of a list or string (negative counts from the end).",
      [](Interpreter& in, CallArgs& a) {
        a.expect_count(2, 3);
        bool is_string = a[0].type() == Type::String;
        std::vector<Value> items = is_string ? std::vector<Value>{} : as_sequence(in, a, 0, "xs");
        int64_t n = is_string ? static_cast<int64_t>(utf8_length(a[0].as<StringObj>()->text))
                              : static_cast<int64_t>(items.size());
        auto clamp = [n](int64_t i) { return std::clamp(i < 0 ? i + n : i, int64_t{0}, n); };
        int64_t s = clamp(a.get_int(1, "start")), e = clamp(a.get_int(2, "end", n));
        if (e < s) e = s;
        if (is_string) {
          const std::string& text = a[0].as<StringObj>()->text;
          size_t from = utf8_offset(text, static_cast<size_t>(s));
          size_t to = from + utf8_offset(text.substr(from), static_cast<size_t>(e - s));
          return make_string(text.substr(from, to - from));
        }
        return make_list(std::vector<Value>(items.begin() + s, items.begin() + e));
      });
  def(in, "lists", "sort(xs, key: nil)", "A sorted copy (stable); key(x) gives the sort key.",
      [](Interpreter& in, CallArgs& a) {
        a.expect_count(1, 2);
        std::vector<Value> items = as_sequence(in, a, 0, "xs");
        const Value* key = a.find(1, "key");
        std::vector<std::pair<Value, size_t>> keyed;
        for (size_t i = 0; i < items.size(); ++i)
          keyed.emplace_back(key && !key->is_nil() ? in.call(*key, {items[i]}) : items[i], i);
        std::string fn = a.function();
        std::stable_sort(keyed.begin(), keyed.end(), [&](const auto& x, const auto& y) {
          return order(x.first, y.first, fn) < 0;
        });
        std::vector<Value> out;
        for (auto& k : keyed) out.push_back(items[k.second]);
        return make_list(std::move(out));
      });
  def(in, "lists", "reverse(xs)", "A reversed copy.", [](Interpreter& in, CallArgs& a) {
    a.expect_count(1, 1);
    std::vector<Value> items = as_sequence(in, a, 0, "xs");
    std::reverse(items.begin(), items.end());
    return make_list(std::move(items));
  });
  def(in, "lists", "map(xs, f)", "A list of f(x) for every x.", [](Interpreter& in, CallArgs& a) {
    a.expect_count(2, 2);
    std::vector<Value> out;
    for (Value& x : as_sequence(in, a, 0, "xs"))
      out.push_back(in.call(a.get_function(1, "f"), {x}));
    return make_list(std::move(out));
  });
  def(in, "lists", "filter(xs, f)", "The items x for which f(x) is true, in order.",
      [](Interpreter& in, CallArgs& a) {
        a.expect_count(2, 2);
        std::vector<Value> out;
        for (Value& x : as_sequence(in, a, 0, "xs")) {
          Value keep = in.call(a.get_function(1, "f"), {x});
          if (!keep.is_bool())
            throw Error("filter(): the function must return a bool, got " + type_name(keep));
          if (keep.as_bool()) out.push_back(x);
        }
        return make_list(std::move(out));
      });
  def(in, "lists", "reduce(xs, f, init)", "f(...f(f(init, x0), x1)..., xn).",
      [](Interpreter& in, CallArgs& a) {
        a.expect_count(3, 3);
        Value acc = a[2];
        for (Value& x : as_sequence(in, a, 0, "xs"))
          acc = in.call(a.get_function(1, "f"), {acc, x});
        return acc;
      });
  def(in, "lists", "enumerate(xs)", "A list of [i, x] pairs, i from 0.",
      [](Interpreter& in, CallArgs& a) {
        a.expect_count(1, 1);
        std::vector<Value> out;
        int64_t i = 0;
        for (Value& x : as_sequence(in, a, 0, "xs"))
          out.push_back(make_list({Value::integer(i++), x}));
        return make_list(std::move(out));
      });
  def(in, "lists", "zip(xs, ys)", "A list of [x, y] pairs, as long as the shorter.",
      [](Interpreter& in, CallArgs& a) {
        a.expect_count(2, 2);
        std::vector<Value> xs = as_sequence(in, a, 0, "xs"), ys = as_sequence(in, a, 1, "ys");
        std::vector<Value> out;
        for (size_t i = 0; i < xs.size() && i < ys.size(); ++i)
          out.push_back(make_list({xs[i], ys[i]}));
        return make_list(std::move(out));
      });
  def(in, "lists", "sum(xs)", "The sum of numbers (0 for none).", [](Interpreter& in, CallArgs& a) {
    a.expect_count(1, 1);
    int64_t isum = 0;
    double fsum = 0;
    bool is_float = false;
    for (Value& x : as_sequence(in, a, 0, "xs")) {
      if (x.is_int() && !is_float) {
        if (__builtin_add_overflow(isum, x.as_int(), &isum)) throw Error("sum(): integer overflow");
      } else if (x.is_number()) {
        if (!is_float) {
          fsum = static_cast<double>(isum);
          is_float = true;
        }
        fsum += x.as_number();
      } else {
        throw Error("sum(): cannot add " + type_name(x));
      }
    }
    return is_float ? Value::number(fsum) : Value::integer(isum);
  });
  for (bool is_min : {true, false}) {
    def(in, "lists", is_min ? "min(xs...)" : "max(xs...)",
        is_min ? "The smallest of the arguments, or of one list."
               : "The largest of the arguments, or of one list.",
        [is_min](Interpreter& in, CallArgs& a) {
          a.expect_count(1, SIZE_MAX);
          std::vector<Value> items = a.size() == 1 ? as_sequence(in, a, 0, "xs") : a.positional();
          if (items.empty()) throw Error(a.function() + "(): no values");
          Value best = items[0];
          for (Value& x : items) {  // the first against itself too: a lone nan is an error as well
            int c = order(x, best, a.function());
            if (is_min ? c < 0 : c > 0) best = x;
          }
          return best;
        });
  }
  def(in, "lists", "any(xs)", "True when some item is true.", [](Interpreter& in, CallArgs& a) {
    a.expect_count(1, 1);
    for (Value& x : as_sequence(in, a, 0, "xs")) {
      if (!x.is_bool()) throw Error("any(): items must be bools, got " + type_name(x));
      if (x.as_bool()) return Value::boolean(true);
    }
    return Value::boolean(false);
  });
  def(in, "lists", "all(xs)", "True when every item is true.", [](Interpreter& in, CallArgs& a) {
    a.expect_count(1, 1);
    for (Value& x : as_sequence(in, a, 0, "xs")) {
      if (!x.is_bool()) throw Error("all(): items must be bools, got " + type_name(x));
      if (!x.as_bool()) return Value::boolean(false);
    }
    return Value::boolean(true);
  });
}

void define_records(Interpreter& in) {
  auto record = [](const CallArgs& a) {
    const Value& v = a.get(0, "r");
    if (v.type() != Type::Record) a.type_error("r", "a record", v);
    return v.as<RecordObj>();
  };
  def(in, "records", "keys(r)", "The record's field names, in order.",
      [record](Interpreter&, CallArgs& a) {
        a.expect_count(1, 1);
        std::vector<Value> out;
        for (auto& f : record(a)->fields) out.push_back(make_string(f.first));
        return make_list(std::move(out));
      });
  def(in, "records", "values(r)", "The record's field values, in order.",
      [record](Interpreter&, CallArgs& a) {
        a.expect_count(1, 1);
        std::vector<Value> out;
        for (auto& f : record(a)->fields) out.push_back(f.second);
        return make_list(std::move(out));
      });
  def(in, "records", "get(r, key, default: nil)",
      "The field named key, or default when it is absent.", [record](Interpreter&, CallArgs& a) {
        a.expect_count(2, 3);
        const Value* v = record(a)->find(a.get_string(1, "key"));
        if (v) return *v;
        const Value* d = a.find(2, "default");
        return d ? *d : Value();
      });
}

void define_strings(Interpreter& in) {
  def(in, "strings", "join(xs, sep: \"\")", "The items' text joined with sep between them.",
      [](Interpreter& in, CallArgs& a) {
        a.expect_count(1, 2);
        std::string sep = a.get_string(1, "sep", ""), out;
        auto append = [&](const std::vector<Value>& items) {
          for (size_t i = 0; i < items.size(); ++i) {
            if (i) out += sep;
            if (items[i].type() == Type::String)
              out += items[i].as<StringObj>()->text;
            else
              out += str(items[i]);
          }
        };
        if (a[0].type() == Type::List)
          append(a[0].as<ListObj>()->items);  // no copy
        else
          append(as_sequence(in, a, 0, "xs"));
        return make_string(std::move(out));
      });
  def(in, "strings", "split(s, sep: \" \")", "The pieces of s between occurrences of sep.",
      [](Interpreter&, CallArgs& a) {
        a.expect_count(1, 2);
        const std::string& s = a.get_string(0, "s");
        std::string sep = a.get_string(1, "sep", " ");
        if (sep.empty()) throw Error("split(): the separator is empty");
        std::vector<Value> out;
        for (std::string& piece : split_on(s, sep)) out.push_back(make_string(std::move(piece)));
        return make_list(std::move(out));
      });
  def(in, "strings", "upper(s)", "s in upper case (ASCII).", [](Interpreter&, CallArgs& a) {
    a.expect_count(1, 1);
    std::string s = a.get_string(0, "s");
    for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    return make_string(s);
  });
  def(in, "strings", "lower(s)", "s in lower case (ASCII).", [](Interpreter&, CallArgs& a) {
    a.expect_count(1, 1);
    std::string s = a.get_string(0, "s");
    for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return make_string(s);
  });
  def(in, "strings", "trim(s)", "s without leading and trailing blanks.",
      [](Interpreter&, CallArgs& a) {
        a.expect_count(1, 1);
        return make_string(trim_blanks(a.get_string(0, "s")));
      });
  def(in, "strings", "replace(s, old, new)", "s with every occurrence of old replaced by new.",
      [](Interpreter&, CallArgs& a) {
        a.expect_count(3, 3);
        std::string s = a.get_string(0, "s");
        const std::string& from = a.get_string(1, "old");
        const std::string& to = a.get_string(2, "new");
        if (from.empty()) throw Error("replace(): 'old' is empty");
        std::string out;
        size_t start = 0, at;
        while ((at = s.find(from, start)) != std::string::npos) {
          out += s.substr(start, at - start) + to;
          start = at + from.size();
        }
        return make_string(out + s.substr(start));
      });
  def(in, "strings", "starts_with(s, prefix)", "Whether s begins with prefix.",
      [](Interpreter&, CallArgs& a) {
        a.expect_count(2, 2);
        return Value::boolean(a.get_string(0, "s").rfind(a.get_string(1, "prefix"), 0) == 0);
      });
  def(in, "strings", "ends_with(s, suffix)", "Whether s ends with suffix.",
      [](Interpreter&, CallArgs& a) {
        a.expect_count(2, 2);
        const std::string& s = a.get_string(0, "s");
        const std::string& t = a.get_string(1, "suffix");
        return Value::boolean(s.size() >= t.size() &&
                              s.compare(s.size() - t.size(), t.size(), t) == 0);
      });
  def(in, "strings", "fmt(x, digits: 2)", "A number as text with a fixed number of decimals.",
      [](Interpreter&, CallArgs& a) {
        a.expect_count(1, 2);
        double x = a.get_number(0, "x");
        int64_t digits = a.get_int(1, "digits", 2);
        if (digits < 0 || digits > 17) throw Error("fmt(): digits must be 0 to 17");
        char buf[512];
        std::snprintf(buf, sizeof buf, "%.*f", static_cast<int>(digits), x);
        return make_string(buf);
      });
  def(in, "strings", "pad(x, width, align: \"left\")",
      "x's text padded with spaces to width; align is \"left\", \"right\" or \"center\".",
      [](Interpreter&, CallArgs& a) {
        a.expect_count(2, 3);
        std::string s = str(a[0]);
        int64_t width = a.get_int(1, "width");
        if (width > 10000) throw Error("pad(): width too large");
        std::string align = a.get_string(2, "align", "left");
        if (align != "left" && align != "right" && align != "center")
          throw Error("pad(): align must be \"left\", \"right\" or \"center\", got \"" + align +
                      "\"");
        int64_t fill = std::max<int64_t>(0, width - static_cast<int64_t>(utf8_length(s)));
        if (align == "left") return make_string(s + std::string(fill, ' '));
        if (align == "right") return make_string(std::string(fill, ' ') + s);
        return make_string(std::string(fill / 2, ' ') + s + std::string(fill - fill / 2, ' '));
      });
}

void define_math(Interpreter& in) {
  def(in, "math", "abs(x)", "The absolute value.", [](Interpreter&, CallArgs& a) {
    a.expect_count(1, 1);
    const Value& v = a[0];
    if (v.is_int()) {
      if (v.as_int() == INT64_MIN) throw Error("abs(): integer overflow");
      return Value::integer(v.as_int() < 0 ? -v.as_int() : v.as_int());
    }
    return Value::number(std::fabs(number_arg(a, 0)));
  });
  def(in, "math", "floor(x)", "The largest int not above x.", [](Interpreter&, CallArgs& a) {
    a.expect_count(1, 1);
    return a[0].is_int() ? a[0] : Value::integer(to_int(a, std::floor(number_arg(a, 0))));
  });
  def(in, "math", "ceil(x)", "The smallest int not below x.", [](Interpreter&, CallArgs& a) {
    a.expect_count(1, 1);
    return a[0].is_int() ? a[0] : Value::integer(to_int(a, std::ceil(number_arg(a, 0))));
  });
  def(in, "math", "round(x, digits: 0)", "x rounded half away from zero; an int when digits is 0.",
      [](Interpreter&, CallArgs& a) {
        a.expect_count(1, 2);
        double x = number_arg(a, 0);
        int64_t digits = a.get_int(1, "digits", 0);
        if (digits == 0) return a[0].is_int() ? a[0] : Value::integer(to_int(a, std::round(x)));
        if (digits < 0 || digits > 15) throw Error("round(): digits must be 0 to 15");
        double scale = std::pow(10.0, static_cast<double>(digits));
        return Value::number(std::round(x * scale) / scale);
      });
  def(in, "math", "sqrt(x)", "The square root.", [](Interpreter&, CallArgs& a) {
    return math1(a, std::sqrt, "square root of a negative number");
  });
  def(in, "math", "exp(x)", "e to the power x.",
      [](Interpreter&, CallArgs& a) { return math1(a, std::exp, "domain error"); });
  def(in, "math", "log(x)", "The natural logarithm.", [](Interpreter&, CallArgs& a) {
    return math1(a, std::log, "logarithm of a negative number");
  });
  def(in, "math", "sin(x)", "The sine (radians).",
      [](Interpreter&, CallArgs& a) { return math1(a, std::sin, "domain error"); });
  def(in, "math", "cos(x)", "The cosine (radians).",
      [](Interpreter&, CallArgs& a) { return math1(a, std::cos, "domain error"); });
  def(in, "math", "pow(x, y)", "x to the power y (an int for int x and non-negative int y).",
      [](Interpreter&, CallArgs& a) {
        a.expect_count(2, 2);
        if (a[0].is_int() && a[1].is_int() && a[1].as_int() >= 0) {
          int64_t base = a[0].as_int(), e = a[1].as_int(), r = 1;
          while (e-- > 0)
            if (__builtin_mul_overflow(r, base, &r)) throw Error("pow(): integer overflow");
          return Value::integer(r);
        }
        return Value::number(std::pow(a.get_number(0, "x"), a.get_number(1, "y")));
      });
}

void define_files(Interpreter& in) {
  def(in, "files", "read(path)", "The contents of a text file.", [](Interpreter&, CallArgs& a) {
    a.expect_count(1, 1);
    const std::string& path = a.get_string(0, "path");
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec))
      throw Error("read(): '" + path + "' is a directory");
    std::ifstream f(path, std::ios::binary);
    if (!f) throw Error("read(): cannot open '" + path + "'");
    std::ostringstream ss;
    ss << f.rdbuf();
    return make_string(ss.str());
  });
  def(in, "files", "write(path, text)",
      "Writes text to a file (via a temporary name, so a crash never leaves half a file).",
      [](Interpreter&, CallArgs& a) {
        a.expect_count(2, 2);
        return make_string(atomic_write(a.get_string(0, "path"), str(a[1])));
      });
  def(in, "files", "exists(path)", "Whether a file or folder exists.",
      [](Interpreter&, CallArgs& a) {
        a.expect_count(1, 1);
        std::error_code ec;
        return Value::boolean(std::filesystem::exists(a.get_string(0, "path"), ec));
      });
  def(in, "files", "out(name)",
      "The path of name inside the run's --out folder (default out/), created if needed; a name "
      "that "
      "leaves the folder is an error.",
      [](Interpreter& in, CallArgs& a) {
        a.expect_count(1, 1);
        const std::filesystem::path dir = in.options().out_dir;
        const std::string& name = a.get_string(0, "name");
        std::filesystem::path inside = std::filesystem::path(name).lexically_normal();
        if (inside.is_absolute() || (!inside.empty() && *inside.begin() == ".."))
          throw Error("out(): '" + name + "' leaves the output folder; give a name inside it");
        std::error_code ec;
        std::filesystem::create_directories(dir, ec);
        if (ec) throw Error("out(): cannot create '" + dir.string() + "': " + ec.message());
        return make_string((dir / name).string());
      });
  def(in, "files", "param(name, default)",
      "The value given by `tessera run --set name=value`, read as the type of default; else "
      "default. A list default reads a comma-separated list (brackets optional), each item as the "
      "type of the default's first.",
      [](Interpreter& in, CallArgs& a) {
        a.expect_count(2, 2);
        const std::string& name = a.get_string(0, "name");
        const Value& fallback = a[1];
        auto it = in.options().params.find(name);
        if (it == in.options().params.end()) return fallback;
        const std::string& text = it->second;
        auto bad = [&](const std::string& what) {
          return Error("param(): --set " + name + "=" + text + what + " (the default is " +
                       repr(fallback) + ")");
        };
        if (fallback.type() != Type::List) {
          if (std::optional<Value> v = parse_param(text, fallback)) return *v;
          throw bad(std::string(" is not ") + param_kind(fallback));
        }
        const std::vector<Value>& given = fallback.as<ListObj>()->items;
        std::string inside = trim_blanks(text);
        if (inside.size() >= 2 && inside.front() == '[' && inside.back() == ']')
          inside = trim_blanks(inside.substr(1, inside.size() - 2));
        std::vector<Value> items;
        if (inside.empty()) return make_list();
        for (const std::string& item : split_on(inside, ",")) {
          const std::string t = trim_blanks(item);
          // An empty default says nothing of its items' type: each reads as a number if it is one.
          if (given.empty()) {
            items.push_back(guess_param(t));
          } else if (std::optional<Value> v = parse_param(t, given.front())) {
            items.push_back(*v);
          } else {
            throw bad(": item '" + t + "' is not " + param_kind(given.front()));
          }
        }
        return make_list(std::move(items));
      });
}

}  // namespace

void define_core_builtins(Interpreter& in) {
  define_values(in);
  define_lists(in);
  define_records(in);
  define_strings(in);
  define_math(in);
  define_files(in);
}

}  // namespace tess::lang
