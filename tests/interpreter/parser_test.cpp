// Parser: operator precedence and associativity (the tree, fully parenthesised), the errors of
// malformed operator sequences, `require` constraints as trees, and string escapes.
#include "parser.hpp"

#include <gtest/gtest.h>

#include <sstream>

namespace tess::lang {
namespace {

// The tree of an expression, with every operator application in parentheses.
std::string tree(const Node& n) {
  if (auto* b = dynamic_cast<const Binary*>(&n))
    return "(" + tree(*b->left) + " " + op_text(b->op) + " " + tree(*b->right) + ")";
  if (auto* l = dynamic_cast<const Logical*>(&n))
    return "(" + tree(*l->left) + (l->is_and ? " and " : " or ") + tree(*l->right) + ")";
  if (auto* u = dynamic_cast<const Unary*>(&n))
    return std::string("(") + op_text(u->op) + " " + tree(*u->operand) + ")";
  if (auto* g = dynamic_cast<const GlobalRef*>(&n)) return g->name;
  if (auto* c = dynamic_cast<const Call*>(&n)) return tree(*c->callee) + "()";
  if (auto* lit = dynamic_cast<const Literal*>(&n)) return str(lit->value);
  return "?";
}

std::string cond_tree(const SpaceSpec::Cond& c) {
  using K = SpaceSpec::Cond::Kind;
  auto kids = [&](const char* sep) {
    std::string s;
    for (size_t i = 0; i < c.kids.size(); ++i) s += (i ? sep : "") + cond_tree(c.kids[i]);
    return s;
  };
  std::string at = "@" + std::to_string(c.pos.col);
  switch (c.kind) {
    case K::Compare:
      return "(" + kids((" " + c.op + " ").c_str()) + ")" + at;
    case K::In:
      return "(" + kids(" in ") + ")" + at;
    case K::And:
      return "(" + kids(" and ") + ")" + at;
    case K::Or:
      return "(" + kids(" or ") + ")" + at;
    case K::Implies:
      return "(" + kids(" => ") + ")" + at;
    case K::Not:
      return "(not " + kids("") + ")" + at;
    case K::Name:
      return c.name + at;
    case K::Literal:
      return "<" + repr(c.literal) + ">" + at;
    case K::List:
      return "[" + kids(", ") + "]" + at;
  }
  return "?";
}

struct Parsed {
  Program program;
  Module module;
  std::string error;  // the formatted syntax errors, or empty
};

std::unique_ptr<Parsed> parse(const std::string& text) {
  auto p = std::make_unique<Parsed>();
  p->program.source = std::make_shared<Source>("t.tess", text);
  try {
    parse_program(p->program, p->module, [](const std::string&) { return true; });
  } catch (const ScriptError& e) {
    p->error = e.formatted();
  }
  return p;
}

const Node& first_statement(const Parsed& p) {
  return *static_cast<const Block&>(*p.program.main->body).statements.at(0);
}

// The parenthesised tree of one expression, or its first syntax error's message.
std::string expr(const std::string& text) {
  auto p = parse(text);
  if (!p->error.empty()) return p->error.substr(0, p->error.find('\n'));
  return tree(first_statement(*p));
}

// The constraints of `space S { a: [x, y] <requires_text> }`, one per line.
std::string constraints(const std::string& requires_text) {
  auto p = parse("space S {\n  a: [x, y]\n  " + requires_text + "\n}");
  if (!p->error.empty()) return p->error.substr(0, p->error.find('\n'));
  auto& let = static_cast<const Let&>(first_statement(*p));
  auto& space = static_cast<const SpaceDeclaration&>(*let.value);
  std::string out;
  for (const auto& c : space.constraints) out += cond_tree(c) + " {" + c.text + "}\n";
  return out;
}

std::vector<Value> levels(const std::string& list) {
  auto p = parse("space S {\n  a: " + list + "\n}");
  EXPECT_EQ(p->error, "");
  if (!p->error.empty()) return {};
  auto& let = static_cast<const Let&>(first_statement(*p));
  return static_cast<const SpaceDeclaration&>(*let.value).factors.at(0).literal;
}

std::string string_value(const std::string& literal) {
  auto p = parse(literal);
  if (!p->error.empty()) return p->error.substr(0, p->error.find('\n'));
  return str(static_cast<const Literal&>(first_statement(*p)).value);
}

TEST(Precedence, EachLevelBindsTighterThanTheOneBefore) {
  EXPECT_EQ(expr("a or b and c"), "(a or (b and c))");
  EXPECT_EQ(expr("a and b or c"), "((a and b) or c)");
  EXPECT_EQ(expr("not a and b"), "((not a) and b)");
  EXPECT_EQ(expr("not a == b"), "(not (a == b))");
  EXPECT_EQ(expr("a == b | c"), "(a == (b | c))");
  EXPECT_EQ(expr("a | b & c"), "(a | (b & c))");
  EXPECT_EQ(expr("a & b..c"), "(a & (b .. c))");
  EXPECT_EQ(expr("a..b + c"), "(a .. (b + c))");
  EXPECT_EQ(expr("a + b * c"), "(a + (b * c))");
  EXPECT_EQ(expr("-a * b"), "((- a) * b)");
  EXPECT_EQ(expr("-f()"), "(- f())");
  EXPECT_EQ(expr("a * b + c < d | e and not f or g"),
            "(((((a * b) + c) < (d | e)) and (not f)) or g)");
}

TEST(Precedence, EveryOperatorOfALevel) {
  for (const char* op : {"==", "!=", "<", "<=", ">", ">=", "in", "not in"})
    EXPECT_EQ(expr(std::string("a + b ") + op + " c"), std::string("((a + b) ") + op + " c)");
  for (const char* op : {"*", "/", "//", "%"})
    EXPECT_EQ(expr(std::string("a - b ") + op + " c"), std::string("(a - (b ") + op + " c))");
}

TEST(Precedence, Associativity) {
  EXPECT_EQ(expr("a or b or c"), "((a or b) or c)");
  EXPECT_EQ(expr("a and b and c"), "((a and b) and c)");
  EXPECT_EQ(expr("not not a"), "(not (not a))");
  EXPECT_EQ(expr("a | b | c"), "((a | b) | c)");
  EXPECT_EQ(expr("a & b & c"), "((a & b) & c)");
  EXPECT_EQ(expr("a - b + c"), "((a - b) + c)");
  EXPECT_EQ(expr("a / b * c % d // e"), "((((a / b) * c) % d) // e)");
  EXPECT_EQ(expr("- - a"), "(- (- a))");
  EXPECT_EQ(expr("1..2 | 3"), "((1 .. 2) | 3)");
  EXPECT_EQ(expr("a < b and c"), "((a < b) and c)");
}

TEST(Precedence, NonAssociativeLevelsAndMisplacedOperators) {
  EXPECT_EQ(expr("a < b < c"),
            "t.tess:1:7: error: comparisons do not chain; write 'a < b and b < c'");
  EXPECT_EQ(expr("a == b in c"),
            "t.tess:1:8: error: comparisons do not chain; write 'a < b and b < c'");
  EXPECT_EQ(expr("a < b not in c"),
            "t.tess:1:7: error: expected a new line or ';' after the statement, found 'not'");
  EXPECT_EQ(expr("1..2..3"),
            "t.tess:1:5: error: expected a new line or ';' after the statement, found '..'");
  EXPECT_EQ(expr("x | 1..2..3"),
            "t.tess:1:9: error: expected a new line or ';' after the statement, found '..'");
  EXPECT_EQ(expr("a == not b"), "t.tess:1:6: error: expected an expression, found 'not'");
  EXPECT_EQ(expr("a + not b"), "t.tess:1:5: error: expected an expression, found 'not'");
  EXPECT_EQ(expr("a or"), "t.tess:1:5: error: expected an expression, found end of file");
}

TEST(Precedence, NegativeLiteralsAndLineBreaks) {
  EXPECT_EQ(expr("-9223372036854775808"), "-9223372036854775808");
  EXPECT_EQ(expr("- 2 - 3"), "((- 2) - 3)");
  EXPECT_EQ(expr("a\n- b"), "a");  // a '-' on a new line starts a new statement
  EXPECT_EQ(expr("a\n+ b"), "(a + b)");
  EXPECT_EQ(expr("a +\nb"), "(a + b)");
}

TEST(Constraints, TreesOfConditions) {
  EXPECT_EQ(constraints("require a != x"), "(a@11 != x@16)@13 {a != x}\n");
  EXPECT_EQ(constraints("require a == x => a != y or not a == y and a in [x, \"y\"]"),
            "((a@11 == x@16)@13 => ((a@21 != y@26)@23 or ((not (a@35 == y@40)@37)@31 and "
            "(a@46 in [x@52, <\"y\">@55]@51)@48)@42)@28)@18 "
            "{a == x => a != y or not a == y and a in [x, \"y\"]}\n");
  EXPECT_EQ(constraints("require a => a => a"), "(a@11 => (a@16 => a@21)@18)@13 {a => a => a}\n");
  EXPECT_EQ(constraints("require (a == x or a == y) and a not in [x]"),
            "(((a@12 == x@17)@14 or (a@22 == y@27)@24)@19 and "
            "(not (a@34 in [x@44]@43)@40)@40)@30 {(a == x or a == y) and a not in [x]}\n");
  EXPECT_EQ(constraints("require a < -2.5\n  require 3 >= a; require true"),
            "(a@11 < <-2.5>@15)@13 {a < -2.5}\n(<3>@11 >= a@16)@13 {3 >= a}\n<true>@27 {true}\n");
}

TEST(Constraints, ErrorsOfMalformedConditions) {
  EXPECT_EQ(constraints("require a < b < c"),
            "t.tess:3:17: error: expected a new line or ';' after the statement, found '<'");
  EXPECT_EQ(constraints("require a + b"),
            "t.tess:3:13: error: expected a new line or ';' after the statement, found '+'");
  EXPECT_EQ(constraints("require a in x"),
            "t.tess:3:16: error: expected '[' after 'in' (a list of levels), found 'x'");
  EXPECT_EQ(constraints("require a == -b"),
            "t.tess:3:17: error: expected a number after '-', found 'b'");
  EXPECT_EQ(constraints("require f(a)"),
            "t.tess:3:12: error: expected a new line or ';' after the statement, found '('");
  EXPECT_EQ(constraints("require a == [x]"),
            "t.tess:3:16: error: expected a factor, a level or '(' in the constraint, found '['");
  EXPECT_EQ(constraints("require a == b == c"),
            "t.tess:3:18: error: expected a new line or ';' after the statement, found '=='");
  EXPECT_EQ(constraints("require --3"),
            "t.tess:3:12: error: expected a number after '-', found '-'");
  EXPECT_EQ(constraints("require a in (x)"),
            "t.tess:3:16: error: expected '[' after 'in' (a list of levels), found '('");
  EXPECT_EQ(constraints("require a in [a == b]"),
            "t.tess:3:19: error: expected ']' to close the list, found '=='");
  EXPECT_EQ(constraints("require a in [(a == b)]"),
            "(a@11 in [(a@18 == b@23)@20]@16)@13 {a in [(a == b)]}\n");
  EXPECT_EQ(constraints("require not in [x]"),
            "t.tess:3:11: error: expected a factor, a level or '(' in the constraint, found 'not'");
  EXPECT_EQ(constraints("require a == nil"),
            "t.tess:3:16: error: expected a factor, a level or '(' in the constraint, found 'nil'");
  EXPECT_EQ(constraints("require x => y"), "(x@11 => y@16)@13 {x => y}\n");  // not a lambda
  EXPECT_EQ(constraints("require a => b or c => d"),
            "(a@11 => ((b@16 or c@21)@18 => d@26)@23)@13 {a => b or c => d}\n");
  EXPECT_EQ(constraints("require a."),  // an operator at the line's end does not continue it
            "t.tess:3:12: error: expected a new line or ';' after the statement, found '.'");
  EXPECT_EQ(constraints("require a |"),
            "t.tess:3:13: error: expected a new line or ';' after the statement, found '|'");
  EXPECT_EQ(constraints("require -9223372036854775808 == a"),
            "t.tess:3:12: error: integer literal 9223372036854775808 is too large");
  EXPECT_EQ(constraints("require a == \"${x}\""), "(a@11 == <\"\\${x}\">@16)@13 {a == \"${x}\"}\n");
}

TEST(Escapes, InStringLiterals) {
  EXPECT_EQ(string_value(R"("a\nb\tc\\d\"e\$f")"), "a\nb\tc\\d\"e$f");
  EXPECT_EQ(string_value(R"("\${x}")"), "${x}");
  EXPECT_EQ(string_value(R"("\r\0")"), std::string("\r\0", 2));
  EXPECT_EQ(string_value(R"("a\qb")"), "t.tess:1:3: error: unknown escape '\\q' in string");
}

// Level names and constraint strings read the same escapes as string literals (they used to
// keep the letter of \r and \0, and of unknown escapes).
TEST(Escapes, InLevelNamesAndConstraints) {
  std::vector<Value> v = levels(R"(["a\rb", "n\0", "\$x", "\t\n\\\"", "${y}"])");
  ASSERT_EQ(v.size(), 5u);
  EXPECT_EQ(str(v[0]), "a\rb");
  EXPECT_EQ(str(v[1]), std::string("n\0", 2));
  EXPECT_EQ(str(v[2]), "$x");
  EXPECT_EQ(str(v[3]), "\t\n\\\"");
  EXPECT_EQ(str(v[4]), "${y}");  // levels are not interpolated
  EXPECT_EQ(expr("space S {\n  a: [\"a\\qb\"]\n}"),
            "t.tess:2:9: error: unknown escape '\\q' in string");
  EXPECT_EQ(constraints(R"(require a == "x\r")"), "(a@11 == <\"x\\r\">@16)@13 {a == \"x\\r\"}\n");
  EXPECT_EQ(constraints(R"(require a == "x\q")"),
            "t.tess:3:18: error: unknown escape '\\q' in string");
}

}  // namespace
}  // namespace tess::lang
