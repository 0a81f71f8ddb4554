// The evaluator's state: a value stack of local slots, the current function, the script call
// stack (for tracebacks), loaded modules, and the pending break / continue / return.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "ast.hpp"
#include "module.hpp"
#include "tess/lang/interpreter.hpp"

namespace tess::lang {

class Machine {
 public:
  explicit Machine(Interpreter& in);
  ~Machine();

  enum class Control { None, Break, Continue, Return };

  struct Frame {
    const std::string* function;  // nullptr for a main chunk
    SourcePos call_site;          // no source when called from a builtin
  };

  Interpreter& in;
  // Local slots of every active call; everything at or above `sp` is nil.
  std::unique_ptr<Value[]> stack;
  size_t capacity;
  Value* sp;
  Value* fp;
  FunctionObj* closure = nullptr;
  Module* module = nullptr;
  Control control = Control::None;
  Value returned;
  std::vector<Frame> frames;

  std::unique_ptr<Module> main_module;
  std::map<std::string, std::unique_ptr<Module>> modules;  // imported files by absolute path
  std::vector<std::string> loading;                        // import chain, to catch cycles
  std::vector<std::unique_ptr<Program>> programs;          // kept alive: closures point into them

  [[noreturn]] void fail(SourcePos pos, const std::string& message);
  // At `pos`, or at the place an ErrorAt names.
  [[noreturn]] void fail(SourcePos pos, const Error& e);
  void poll(SourcePos pos) {
    if (Interpreter::interrupt_requested.load(std::memory_order_relaxed)) interrupted(pos);
    if (step_limit && ++steps > step_limit) fail(pos, "step limit exceeded");
  }
  int64_t steps = 0, step_limit = 0;
  [[noreturn]] void interrupted(SourcePos pos);

  // Calls `callee` with `n` positional arguments already stored at sp[0..n) and keywords.
  Value call(const Value& callee, size_t n, std::vector<std::pair<std::string, Value>>& keywords,
             SourcePos pos);
  Value call(const Value& callee, std::vector<Value> args, SourcePos pos);

  // Parses and runs a chunk in a module; returns the value of a final expression statement.
  Value run(std::shared_ptr<Source> source, Module& module);
  Program& parse(std::shared_ptr<Source> source, Module& module);
  Value import(const Import& node);

  Value make_space(const SpaceSpec& spec, SourcePos pos);
  void bind_builtins(Module& module);
  std::vector<StackEntry> traceback(SourcePos pos) const;
};

}  // namespace tess::lang
