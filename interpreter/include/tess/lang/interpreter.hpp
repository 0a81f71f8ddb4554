// The interpreter's public face: run scripts and REPL input, register builtins (with the docs
// `:help` and docs/language.md show), call script functions from native code.
#pragma once

#include <atomic>
#include <functional>
#include <iosfwd>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "tess/lang/error.hpp"
#include "tess/lang/space_spec.hpp"
#include "tess/lang/value.hpp"

namespace tess::lang {

class Machine;

// A builtin's arguments: positional values and keyword values, with typed accessors that fail
// with a message naming the builtin and the parameter.
class CallArgs {
 public:
  static constexpr size_t keyword_only = SIZE_MAX;  // as a position: look only for the keyword

  CallArgs(std::string function, std::vector<Value> positional,
           std::vector<std::pair<std::string, Value>> keywords);
  const std::string& function() const { return function_; }
  size_t size() const { return positional_.size(); }
  const Value& operator[](size_t i) const { return positional_[i]; }
  std::vector<Value>& positional() { return positional_; }
  const std::vector<std::pair<std::string, Value>>& keywords() const { return keywords_; }
  std::vector<std::pair<std::string, Value>>& keywords() { return keywords_; }

  // Positional i, or the keyword of that name, or nullptr.
  const Value* find(size_t i, std::string_view name) const;
  const Value* keyword(std::string_view name) const;
  void expect_count(size_t min, size_t max) const;

  int64_t get_int(size_t i, std::string_view name) const;
  int64_t get_int(size_t i, std::string_view name, int64_t fallback) const;
  double get_number(size_t i, std::string_view name) const;
  double get_number(size_t i, std::string_view name, double fallback) const;
  bool get_bool(size_t i, std::string_view name, bool fallback) const;
  const std::string& get_string(size_t i, std::string_view name) const;
  std::string get_string(size_t i, std::string_view name, const std::string& fallback) const;
  ListObj* get_list(size_t i, std::string_view name) const;
  const Value& get_function(size_t i, std::string_view name) const;
  const Value& get(size_t i, std::string_view name) const;  // required, any type

  [[noreturn]] void type_error(std::string_view name, const char* expected, const Value& got) const;

 private:
  std::string function_;
  std::vector<Value> positional_;
  std::vector<std::pair<std::string, Value>> keywords_;
};

struct Builtin {
  std::string name;
  std::string signature;  // "sample(S, n, cover: \"marginals\", seed: 0)"; keywords after ':'
  std::string doc;        // one line
  NativeFn fn;
  std::string group = "core";   // heading in the reference
  bool takes_deferred = false;  // its arguments are given as they are, Deferred ones too
  std::vector<std::string> keywords() const;  // derived from the signature
};

struct Module;

struct Options {
  int max_call_depth = 4000;
  int64_t max_steps = 0;                 // loop iterations + calls before stopping; 0 = no limit
  size_t stack_slots = size_t{1} << 16;  // local variable slots of all active calls
  std::vector<std::string> stdlib_dirs;
  std::vector<std::string> module_dirs;  // TESS_PATH: searched by import after the script's folder
  int64_t seed = 0;
  std::string out_dir = "out";     // where experiments write their files
  int jobs = 0;                    // worker processes; 0 = one per core
  std::string executor = "local";  // where stages run: "local", "slurm" or "inline" (one by one)
  std::string slurm;               // --slurm: sbatch options of the slurm executor
  std::vector<int> plan_cores;     // tessera plan --cores: the core counts to estimate for
  std::map<std::string, std::string> params;  // --set NAME=VALUE, read by param(NAME, default)
};

class Interpreter {
 public:
  explicit Interpreter(Options options = {});
  ~Interpreter();
  Interpreter(const Interpreter&) = delete;
  Interpreter& operator=(const Interpreter&) = delete;

  // Builtins. A second definition of a name replaces the first (find() gives the old one to
  // a replacement that wants to fall back to it).
  void define(Builtin b);
  // The same, the name taken from the signature: define("lists", "push(list, x)", "...", fn).
  void define(const std::string& group, const std::string& signature, std::string doc, NativeFn fn);
  std::shared_ptr<const Builtin> find_builtin(const std::string& name) const;
  std::vector<std::shared_ptr<const Builtin>> builtins() const;  // sorted by group, name

  // `space` blocks are built by the runtime.
  using SpaceMaker = std::function<Value(Interpreter&, const SpaceSpec&)>;
  void set_space_maker(SpaceMaker maker);

  // Runs a file as the main script. Throws ScriptError.
  void run_file(const std::string& path);
  // Runs text in the main module (scripts, -e, and each REPL input); `echo` returns the value
  // of a final expression statement, nil otherwise.
  Value run_text(const std::string& name, const std::string& text);
  // Parses and resolves names without running; the diagnostics of everything wrong.
  std::vector<Diagnostic> check_file(const std::string& path);

  // Calls a script function or builtin from native code.
  Value call(const Value& function, std::vector<Value> args);

  // Names visible at the top level (REPL completion), globals and builtins.
  std::vector<std::string> global_names() const;
  // The type of an expression's value, for the REPL's :type.
  std::string type_of(const std::string& expression);

  std::ostream& out();
  void set_out(std::ostream* out);
  const Options& options() const { return options_; }

  // Set from a signal handler; the evaluator stops with Interrupted at the next check.
  static std::atomic<bool> interrupt_requested;

  Machine& machine() { return *machine_; }
  // "file:line:col" of the builtin call running now, for messages that come later.
  std::string call_site() const;
  SourcePos call_pos() const;
  // Runs `f` after each script, -e text or REPL input has run (to wait for work it started);
  // an Error it throws is the script's error.
  void at_end(std::function<void()> f) { at_end_.push_back(std::move(f)); }

 private:
  Options options_;
  std::unique_ptr<Heap> heap_;
  std::unique_ptr<Machine> machine_;
  std::map<std::string, std::shared_ptr<const Builtin>> builtins_;
  SpaceMaker space_maker_;
  std::ostream* out_;
  std::vector<std::function<void()>> at_end_;
  void run_at_end();
  friend class Machine;
};

// The core builtins (printing, strings, lists, records, math, files).
void define_core_builtins(Interpreter& in);

}  // namespace tess::lang
