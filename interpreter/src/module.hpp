// A module: the globals of one file (or of the REPL session), by slot.
#pragma once

#include <string>
#include <unordered_map>
#include <vector>

#include "tess/lang/value.hpp"

namespace tess::lang {

struct Global {
  std::string name;
  Value value;
  bool declared = false;  // some chunk declares it at top level (let / var / fn / import / space)
  bool defined = false;   // its declaration has run (or it is a builtin)
  bool is_mutable = false;
  bool builtin = false;
};

struct Module {
  std::string path;  // absolute path of the file, empty for the main REPL/-e module
  std::string dir;   // where relative imports start
  std::vector<Global> globals;
  std::unordered_map<std::string, int> index;

  int slot(const std::string& name) {
    auto it = index.find(name);
    if (it != index.end()) return it->second;
    globals.push_back(Global{name, Value(), false, false, false, false});
    int s = static_cast<int>(globals.size()) - 1;
    index.emplace(name, s);
    return s;
  }
};

}  // namespace tess::lang
