// A task space: named factors with named levels, and declarative constraints over them.
// This is the analyzable form the language's `space` blocks compile to; designs consume it.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace tess::design {

struct Level {
  std::string name;              // as written: `cube`, `"red"`, `3`
  std::optional<double> number;  // set when the level is numeric (orderable with < <= > >=)
};

struct Factor {
  std::string name;
  std::vector<Level> levels;
  int find(const std::string& level_name) const;  // index or -1
};

// One side of a comparison: a factor of the space, or a literal level / number.
struct Term {
  enum class Kind { Factor, Level, Number };
  Kind kind = Kind::Level;
  int factor = -1;      // Kind::Factor: index into Space::factors
  std::string text;     // Kind::Level: the level name; Kind::Number: its spelling
  double number = 0.0;  // Kind::Number
};

enum class CmpOp { Eq, Ne, Lt, Le, Gt, Ge };

struct Constraint {
  enum class Kind { Compare, In, And, Or, Not, Implies, Bool };
  Kind kind = Kind::Bool;
  CmpOp cmp = CmpOp::Eq;         // Compare
  Term lhs, rhs;                 // Compare; In uses lhs with `set`
  std::vector<Term> set;         // In
  std::vector<Constraint> kids;  // And/Or/Implies: 2, Not: 1
  bool value = true;             // Bool
  std::string source;            // the constraint as written, for messages
};

// Three-valued truth for partial tuples: Unknown when an unassigned factor decides it.
enum class Truth : int8_t { False = 0, True = 1, Unknown = 2 };

// A tuple holds one level index per factor; kUnset marks a factor not yet assigned.
using Tuple = std::vector<int>;
inline constexpr int kUnset = -1;

struct Space {
  std::string name;
  std::vector<Factor> factors;
  std::vector<Constraint> constraints;

  int find_factor(const std::string& factor_name) const;  // index or -1
  std::vector<int> factor_sizes() const;
  // Every constraint evaluated on a (possibly partial) tuple.
  Truth evaluate(const Tuple& t) const;
  // A full tuple that satisfies every constraint.
  bool valid(const Tuple& t) const { return evaluate(t) == Truth::True; }
  // Factors a constraint reads, sorted and unique.
  static std::vector<int> factors_of(const Constraint& c);
  std::string tuple_text(const Tuple& t) const;  // "(cube, mug)"
};

Truth evaluate(const Constraint& c, const Space& s, const Tuple& t);

}  // namespace tess::design
