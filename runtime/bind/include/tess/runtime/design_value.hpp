// Designs and diagnosis reports as script values, and the builtins that make them.
#pragma once

#include <memory>

#include "tess/design/designs.hpp"
#include "tess/design/error.hpp"
#include "tess/lang/interpreter.hpp"

namespace tess::runtime {

// A design prints as an aligned table; `len`, `D[i]`, `for t in D`, `t in D`, `| & -` work on it.
// Its tuples are records {factor: level}.
class DesignValue : public lang::NativeObject {
 public:
  explicit DesignValue(design::Design d) : design(std::move(d)) {}
  std::string type_name() const override { return "design"; }
  std::string repr() const override;
  bool get_field(const std::string& name, lang::Value& out) const override;
  std::vector<std::string> field_names() const override {
    return {"space", "factors", "notes", "rows"};
  }
  bool length(int64_t& out) const override;
  bool index(lang::Interpreter& in, const lang::Value& key, lang::Value& out) const override;
  bool binary(lang::Interpreter& in, char op, const lang::Value& other,
              lang::Value& out) const override;
  bool contains(lang::Interpreter& in, const lang::Value& item, bool& out) const override;
  bool equals(const NativeObject& other) const override;

  design::Design design;
};

// A list value of strings (level names, notes, paths).
lang::Value string_list(const std::vector<std::string>& xs);

// The script form of a tuple: a record {factor: level} in factor order.
lang::Value tuple_value(const design::Space& s, const design::Tuple& t);

// Runs a design-library call, turning its errors into script errors naming the builtin.
template <class F>
auto guarded(const lang::CallArgs& a, F&& f) {
  try {
    return f();
  } catch (const design::DesignError& e) {
    std::string message = e.what();
    // The library names its operation already ("sample: ..."); say it the script's way.
    if (message.rfind(a.function() + ": ", 0) == 0)
      message = message.substr(a.function().size() + 2);
    throw lang::Error(a.function() + "(): " + message);
  }
}

// The `seed:` keyword, defaulting to the script's seed (0 or more).
uint64_t seed_of(lang::Interpreter& in, const lang::CallArgs& a);

// The design argument i of a builtin, or an error naming the builtin.
const design::Design& design_arg(const lang::CallArgs& a, size_t i, std::string_view name);

void define_design_builtins(lang::Interpreter& in);

}  // namespace tess::runtime
