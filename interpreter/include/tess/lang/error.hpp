// Source text, positions, and the errors scripts see: `file:line:col: error: ...`, the source
// line with a caret, and the script's call stack.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace tess::lang {

struct Source {
  Source(std::string name, std::string text);
  std::string name;  // as shown in messages (the path given on the command line)
  std::string text;
  std::string line(int number) const;  // 1-based, without the newline
 private:
  std::vector<size_t> line_starts_;
};

struct SourcePos {
  const Source* source = nullptr;
  int line = 0;
  int col = 0;
};

struct StackEntry {
  std::string function;  // "f", or empty for the main chunk
  SourcePos where;       // the line running in that function (no source: inside a builtin)
  bool elided = false;   // stands for `function` (a count) of entries left out
};

// One diagnostic: position, message, optional note ("did you mean 'cont'?" goes in the message).
struct Diagnostic {
  SourcePos pos;
  std::string message;
  std::vector<StackEntry> stack;  // innermost first; empty for syntax errors
};

std::string format(const Diagnostic& d);

// A script error carries one or more diagnostics (a syntax error run reports several).
class ScriptError : public std::runtime_error {
 public:
  explicit ScriptError(Diagnostic d);
  explicit ScriptError(std::vector<Diagnostic> ds);
  const std::vector<Diagnostic>& diagnostics() const { return diagnostics_; }
  std::vector<Diagnostic>& diagnostics() { return diagnostics_; }
  std::string formatted() const;

 private:
  std::vector<Diagnostic> diagnostics_;
};

// Thrown by builtins without a position; the call site adds the position and the stack.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// An Error that belongs at another place of the script than where it surfaced: the failure of
// a stage that ran in the background belongs at the call that made it.
class ErrorAt : public Error {
 public:
  ErrorAt(SourcePos at, const std::string& message) : Error(message), pos(at) {}
  SourcePos pos;
};

// Ctrl-C while a script runs.
class Interrupted : public std::runtime_error {
 public:
  Interrupted() : std::runtime_error("interrupted") {}
};

// "did you mean 'x'?" for the closest of candidates within a small edit distance, else "".
std::string suggest(const std::string& name, const std::vector<std::string>& candidates);
int edit_distance(const std::string& a, const std::string& b);

}  // namespace tess::lang
