// What a `space` block says, in a neutral form: factors with their level values and `require`
// constraints as trees over bare names and literals. The runtime turns it into a design space.
#pragma once

#include <string>
#include <vector>

#include "tess/lang/error.hpp"
#include "tess/lang/value.hpp"

namespace tess::lang {

struct SpaceSpec {
  struct Factor {
    std::string name;
    SourcePos pos;
    std::vector<Value> levels;         // strings (bare words), ints, floats or bools
    std::vector<SourcePos> level_pos;  // where each level was written (or the factor's pos)
  };
  struct Cond {
    // Compare: op is one of == != < <= > >=, kids = {lhs, rhs}
    // In: kids = {lhs, List};  And / Or / Implies: 2 kids;  Not: 1 kid
    // Name: a bare word (factor or level);  Literal: value;  List: kids are its items
    enum class Kind { Compare, In, And, Or, Not, Implies, Name, Literal, List };
    Kind kind = Kind::Literal;
    std::string op;    // Compare
    std::string name;  // Name
    Value literal;     // Literal
    std::vector<Cond> kids;
    SourcePos pos;
    std::string text;  // the whole constraint as written (top level only)
  };
  std::string name;
  SourcePos pos;
  std::vector<Factor> factors;
  std::vector<Cond> constraints;
};

}  // namespace tess::lang
