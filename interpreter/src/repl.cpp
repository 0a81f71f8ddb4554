// The REPL. Input is read until its brackets close, then run in the session's module; the value
// of a final expression is echoed. Errors are printed and the session goes on.
#include "tess/lang/repl.hpp"

#include <editline/readline.h>
#include <unistd.h>

#include <cstring>
#include <iostream>

#include "tess/lang/lexer.hpp"

namespace tess::lang {

namespace {

Interpreter* completing = nullptr;  // libedit's completion callback has no user pointer

char* complete_name(const char* text, int state) {
  static std::vector<std::string> names;
  static size_t next;
  if (state == 0) {
    names = completing->global_names();
    for (const char* c : {":help", ":type", ":load", ":quit"}) names.push_back(c);
    next = 0;
  }
  size_t n = std::strlen(text);
  while (next < names.size()) {
    const std::string& name = names[next++];
    if (name.compare(0, n, text) == 0) return strdup(name.c_str());
  }
  return nullptr;
}

char** complete(const char* text, int, int) {
  rl_attempted_completion_over = 1;
  return rl_completion_matches(text, complete_name);
}

std::string trim(const std::string& s) {
  size_t b = s.find_first_not_of(" \t\r\n"), e = s.find_last_not_of(" \t\r\n");
  return b == std::string::npos ? "" : s.substr(b, e - b + 1);
}

class Repl {
 public:
  Repl(Interpreter& in, const ReplOptions& options, bool terminal)
      : in_(in), options_(options), terminal_(terminal) {}

  int run() {
    if (terminal_) {
      std::cout << "tessera REPL. :help for help, :quit (or Ctrl-D) to leave.\n";
      completing = &in_;
      rl_attempted_completion_function = complete;
      using_history();
      if (!options_.history_file.empty()) read_history(options_.history_file.c_str());
    }
    std::string buffer;
    for (;;) {
      std::string line;
      bool got = read_line(buffer.empty() ? ">> " : ".. ", line);
      if (Interpreter::interrupt_requested.exchange(false)) {  // Ctrl-C at the prompt
        buffer.clear();
        if (terminal_) std::cout << "\n";
        continue;
      }
      if (!got) {
        if (!buffer.empty()) evaluate(buffer);
        break;
      }
      if (buffer.empty() && trim(line).rfind(':', 0) == 0) {
        if (!command(trim(line))) break;
        continue;
      }
      buffer += line + "\n";
      if (input_incomplete(buffer)) continue;
      if (terminal_ && !trim(buffer).empty()) add_history(trim(buffer).c_str());
      evaluate(buffer);
      buffer.clear();
    }
    if (terminal_) {
      std::cout << "\n";
      if (!options_.history_file.empty()) write_history(options_.history_file.c_str());
    }
    return 0;
  }

 private:
  bool read_line(const char* prompt, std::string& line) {
    if (terminal_) {
      char* raw = readline(prompt);
      if (!raw) return false;
      line = raw;
      free(raw);
      return true;
    }
    return static_cast<bool>(std::getline(std::cin, line));
  }

  void evaluate(const std::string& text) {
    if (trim(text).empty()) return;
    ++inputs_;
    try {
      Value v = in_.run_text("<repl:" + std::to_string(inputs_) + ">", text);
      if (!v.is_nil()) in_.out() << repr(v) << "\n";
    } catch (const ScriptError& e) {
      in_.out().flush();
      std::cerr << e.formatted();
    }
  }

  // Returns false to end the session.
  bool command(const std::string& line) {
    std::string name = line.substr(0, line.find(' '));
    std::string arg = line.size() > name.size() ? trim(line.substr(name.size())) : "";
    if (name == ":quit" || name == ":q") return false;
    if (name == ":help") return help(arg);
    if (name == ":type") {
      if (arg.empty()) {
        std::cerr << "usage: :type EXPR\n";
        return true;
      }
      try {
        in_.out() << in_.type_of(arg) << "\n";
      } catch (const ScriptError& e) {
        std::cerr << e.formatted();
      }
      return true;
    }
    if (name == ":load") {
      if (arg.empty()) {
        std::cerr << "usage: :load FILE\n";
        return true;
      }
      try {
        in_.run_file(arg);
      } catch (const ScriptError& e) {
        in_.out().flush();
        std::cerr << e.formatted();
      }
      return true;
    }
    std::cerr << "unknown command '" << name << "'"
              << suggest(name, {":help", ":type", ":load", ":quit"}) << "; :help lists them\n";
    return true;
  }

  bool help(const std::string& name) {
    if (name.empty()) {
      in_.out() << "Type tessera code; an expression's value is printed. Commands:\n"
                << "  :help NAME   what a builtin does and how to call it\n"
                << "  :type EXPR   the type of an expression's value\n"
                << "  :load FILE   run a script in this session\n"
                << "  :quit        leave (or Ctrl-D); Ctrl-C stops a running evaluation\n"
                << "Builtins:";
      int column = 0;
      for (const auto& b : in_.builtins()) {
        if (column++ % 8 == 0) in_.out() << "\n ";
        in_.out() << " " << b->name;
      }
      in_.out() << "\n";
      return true;
    }
    if (auto b = in_.find_builtin(name)) {
      in_.out() << b->signature << "\n  " << b->doc << "\n";
      return true;
    }
    std::vector<std::string> names;
    for (const auto& b : in_.builtins()) names.push_back(b->name);
    std::cerr << "no builtin named '" << name << "'" << suggest(name, names) << "\n";
    return true;
  }

  Interpreter& in_;
  const ReplOptions& options_;
  bool terminal_;
  int inputs_ = 0;
};

}  // namespace

int run_repl(Interpreter& in, const ReplOptions& options) {
  return Repl(in, options, isatty(STDIN_FILENO)).run();
}

}  // namespace tess::lang
