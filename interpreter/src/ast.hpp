// The syntax tree. Names are resolved while parsing: a node knows whether it reads a local slot,
// a captured variable (upvalue) or a module global. Each node evaluates itself (eval.cpp).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "tess/lang/error.hpp"
#include "tess/lang/space_spec.hpp"
#include "tess/lang/value.hpp"

namespace tess::lang {

class Machine;
struct FunctionDecl;

struct Node {
  explicit Node(SourcePos p) : pos(p) {}
  virtual ~Node() = default;
  virtual Value eval(Machine& m) const = 0;
  // Statements that are not expressions (let, for...) give no value to a block's result.
  virtual bool is_expression() const { return true; }
  SourcePos pos;
};
using NodePtr = std::unique_ptr<Node>;

// A declared name: a local slot of a function, or a module global.
struct Decl {
  std::string name;
  SourcePos pos;
  bool is_mutable = false;
  bool global = false;
  int slot = -1;          // local slot, or global slot when global
  bool captured = false;  // some inner function captures it: its slot holds a CellObj
  FunctionDecl* owner = nullptr;
};

struct Capture {
  bool from_parent_local;  // parent's local slot (holding a cell) or parent's own capture
  int index;
  Decl* decl;
};

struct FunctionDecl {
  std::string name;
  SourcePos pos;
  std::vector<Decl*> params;
  std::vector<NodePtr> defaults;  // parallel to params; null when required
  NodePtr body;
  int slots = 0;
  std::vector<Capture> captures;
  FunctionDecl* parent = nullptr;
  bool is_script = false;  // a file's or REPL input's main chunk
};

struct Literal : Node {
  Literal(SourcePos p, Value v) : Node(p), value(std::move(v)) {}
  Value eval(Machine& m) const override;
  Value value;
};

struct Interpolation : Node {
  using Node::Node;
  Value eval(Machine& m) const override;
  std::vector<NodePtr> parts;
};

struct LocalRef : Node {
  LocalRef(SourcePos p, Decl* d) : Node(p), decl(d) {}
  Value eval(Machine& m) const override;
  Decl* decl;
};

struct UpvalueRef : Node {
  UpvalueRef(SourcePos p, int i, Decl* d) : Node(p), index(i), decl(d) {}
  Value eval(Machine& m) const override;
  int index;
  Decl* decl;
};

struct GlobalRef : Node {
  GlobalRef(SourcePos p, int s, std::string n) : Node(p), slot(s), name(std::move(n)) {}
  Value eval(Machine& m) const override;
  int slot;
  std::string name;
};

// `name = value` for any kind of variable reference.
struct Assign : Node {
  Assign(SourcePos p, NodePtr t, NodePtr v) : Node(p), target(std::move(t)), value(std::move(v)) {}
  Value eval(Machine& m) const override;
  bool is_expression() const override { return false; }
  NodePtr target;  // LocalRef, UpvalueRef or GlobalRef
  NodePtr value;
};

struct SetIndex : Node {
  using Node::Node;
  Value eval(Machine& m) const override;
  bool is_expression() const override { return false; }
  NodePtr object, key, value;
};

struct SetField : Node {
  using Node::Node;
  Value eval(Machine& m) const override;
  bool is_expression() const override { return false; }
  NodePtr object, value;
  std::string name;
};

enum class Op {
  Add,
  Sub,
  Mul,
  Div,
  FloorDiv,
  Mod,
  Eq,
  Ne,
  Lt,
  Le,
  Gt,
  Ge,
  In,
  NotIn,
  Range,
  Union,
  Intersect,
  Neg,
  Not
};
const char* op_text(Op op);

struct Unary : Node {
  Unary(SourcePos p, Op o, NodePtr e) : Node(p), op(o), operand(std::move(e)) {}
  Value eval(Machine& m) const override;
  Op op;
  NodePtr operand;
};

struct Binary : Node {
  Binary(SourcePos p, Op o, NodePtr l, NodePtr r)
      : Node(p), op(o), left(std::move(l)), right(std::move(r)) {}
  Value eval(Machine& m) const override;
  Op op;
  NodePtr left, right;
};

struct Logical : Node {
  Logical(SourcePos p, bool a, NodePtr l, NodePtr r)
      : Node(p), is_and(a), left(std::move(l)), right(std::move(r)) {}
  Value eval(Machine& m) const override;
  bool is_and;
  NodePtr left, right;
};

struct Arguments {
  std::vector<NodePtr> positional;
  std::vector<std::string> keyword_names;
  std::vector<NodePtr> keyword_values;
  std::vector<SourcePos> keyword_pos;
};

struct Call : Node {
  using Node::Node;
  Value eval(Machine& m) const override;
  NodePtr callee;
  Arguments args;
};

// `x.f(args)`: x's field f if it has one, else the function f in scope called as f(x, args).
struct MethodCall : Node {
  using Node::Node;
  Value eval(Machine& m) const override;
  NodePtr object;
  std::string name;
  NodePtr function;  // the name `f` resolved in scope
  Arguments args;
};

struct Index : Node {
  using Node::Node;
  Value eval(Machine& m) const override;
  NodePtr object, key;
};

struct Field : Node {
  using Node::Node;
  Value eval(Machine& m) const override;
  NodePtr object;
  std::string name;
};

struct ListLiteral : Node {
  using Node::Node;
  Value eval(Machine& m) const override;
  std::vector<NodePtr> items;
};

struct RecordLiteral : Node {
  using Node::Node;
  Value eval(Machine& m) const override;
  std::vector<std::string> names;
  std::vector<NodePtr> values;
};

struct Lambda : Node {
  Lambda(SourcePos p, FunctionDecl* f) : Node(p), function(f) {}
  Value eval(Machine& m) const override;
  FunctionDecl* function;
};

struct Block : Node {
  using Node::Node;
  Value eval(Machine& m) const override;
  std::vector<NodePtr> statements;
};

struct If : Node {
  using Node::Node;
  Value eval(Machine& m) const override;
  NodePtr condition, then_branch, else_branch;  // else may be null, a Block or an If
};

struct While : Node {
  using Node::Node;
  Value eval(Machine& m) const override;
  bool is_expression() const override { return false; }
  NodePtr condition, body;
};

struct For : Node {
  using Node::Node;
  Value eval(Machine& m) const override;
  bool is_expression() const override { return false; }
  Decl* variable = nullptr;
  NodePtr iterable, body;
};

// let / var / fn name / import / space: evaluate and bind.
struct Let : Node {
  using Node::Node;
  Value eval(Machine& m) const override;
  bool is_expression() const override { return false; }
  Decl* decl = nullptr;
  NodePtr value;
};

struct Return : Node {
  using Node::Node;
  Value eval(Machine& m) const override;
  bool is_expression() const override { return false; }
  NodePtr value;  // may be null
};

struct Jump : Node {  // break / continue
  Jump(SourcePos p, bool b) : Node(p), is_break(b) {}
  Value eval(Machine& m) const override;
  bool is_expression() const override { return false; }
  bool is_break;
};

struct Import : Node {
  using Node::Node;
  Value eval(Machine& m) const override;
  std::string name;  // `import tasks` or `import "lib/x.tess"`
  bool is_path = false;
};

struct SpaceDeclaration : Node {
  using Node::Node;
  Value eval(Machine& m) const override;
  std::string name;
  struct FactorNode {
    std::string name;
    SourcePos pos;
    NodePtr levels;              // an expression, or null when written as [bare, words]
    std::vector<Value> literal;  // bare words / literals written in [...]
    std::vector<SourcePos> literal_pos;
  };
  std::vector<FactorNode> factors;
  std::vector<SpaceSpec::Cond> constraints;
};

// A parsed chunk: owns every node, declaration and function of one file or REPL input.
struct Program {
  std::shared_ptr<Source> source;
  std::vector<std::unique_ptr<Decl>> decls;
  std::vector<std::unique_ptr<FunctionDecl>> functions;
  FunctionDecl* main = nullptr;
};

}  // namespace tess::lang
