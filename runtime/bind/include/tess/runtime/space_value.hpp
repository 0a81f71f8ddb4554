// A design space as a script value, and its construction from a `space` block.
#pragma once

#include <memory>

#include "tess/design/space.hpp"
#include "tess/lang/interpreter.hpp"

namespace tess::runtime {

class SpaceValue : public lang::NativeObject {
 public:
  explicit SpaceValue(std::shared_ptr<const design::Space> s) : space(std::move(s)) {}
  std::string type_name() const override { return "space"; }
  std::string repr() const override;
  bool get_field(const std::string& name, lang::Value& out) const override;
  std::vector<std::string> field_names() const override;
  bool equals(const NativeObject& other) const override;
  // S["o1"] is the factor o1, S[0] the first factor.
  bool index(lang::Interpreter& in, const lang::Value& key, lang::Value& out) const override;
  bool length(int64_t& out) const override;

  std::shared_ptr<const design::Space> space;
};

class FactorValue : public lang::NativeObject {
 public:
  FactorValue(std::shared_ptr<const design::Space> s, int i) : space(std::move(s)), factor(i) {}
  std::string type_name() const override { return "factor"; }
  std::string repr() const override;
  bool get_field(const std::string& name, lang::Value& out) const override;
  std::vector<std::string> field_names() const override { return {"name", "levels"}; }
  bool length(int64_t& out) const override;
  bool index(lang::Interpreter& in, const lang::Value& key, lang::Value& out) const override;

  std::shared_ptr<const design::Space> space;
  int factor;
};

// Builds and checks a space from what the block says; errors point into the block.
lang::Value make_space(lang::Interpreter& in, const lang::SpaceSpec& spec);

// The space argument i of a builtin (a space value), or an error naming the builtin.
std::shared_ptr<const design::Space> space_arg(const lang::CallArgs& a, size_t i,
                                               std::string_view name);

// A full tuple given as a list of levels (in factor order) or a record {factor: level};
// errors name the builtin `function`.
design::Tuple to_tuple(const design::Space& s, const lang::Value& v, const std::string& function);

// The script value of a level: its number when numeric, else its name.
lang::Value level_value(const design::Level& level);

void define_space_builtins(lang::Interpreter& in);

}  // namespace tess::runtime
