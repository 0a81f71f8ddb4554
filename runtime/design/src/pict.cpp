// PICT model reader: a line-oriented parameter section, then constraints parsed by recursive
// descent, one function per grammar rule.
#include "tess/design/pict.hpp"

#include <cctype>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "tess/design/design.hpp"

namespace tess::design {

namespace {

std::string trim(const std::string& s) {
  size_t a = s.find_first_not_of(" \t\r"), b = s.find_last_not_of(" \t\r");
  return a == std::string::npos ? "" : s.substr(a, b - a + 1);
}

std::string upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

bool parse_number(const std::string& s, double& out) {
  if (s.empty()) return false;
  std::istringstream in(s);
  in >> out;
  return in && in.peek() == EOF;
}

struct Token {
  enum class Kind { Param, String, Number, Word, Op, Punct, End };
  Kind kind = Kind::End;
  std::string text;  // Param: the name inside [ ]; Word: upper-cased; others as written
  int line = 0, col = 0;
  size_t begin = 0, end = 0;  // offsets into the source, for constraint text
};

class Parser {
 public:
  Parser(const std::string& text, const std::string& filename) : src_(text), file_(filename) {}

  Space parse() {
    space_.name = stem(file_);
    parameters();
    while (peek().kind != Token::Kind::End) space_.constraints.push_back(constraint());
    check_space(space_);
    return space_;
  }

 private:
  [[noreturn]] void fail(int line, int col, const std::string& message) const {
    throw DesignError(file_ + ":" + std::to_string(line) + ":" + std::to_string(col) + ": " +
                      message);
  }
  [[noreturn]] void fail(const Token& t, const std::string& message) const {
    fail(t.line, t.col, message);
  }

  static std::string stem(const std::string& path) {
    size_t slash = path.find_last_of('/');
    std::string base = slash == std::string::npos ? path : path.substr(slash + 1);
    size_t dot = base.find_last_of('.');
    return dot == std::string::npos || dot == 0 ? base : base.substr(0, dot);
  }

  // parameters := { Name ':' value { ',' value } NEWLINE } until the first constraint line
  void parameters() {
    int line = 0;
    while (pos_ < src_.size()) {
      size_t eol = src_.find('\n', pos_);
      if (eol == std::string::npos) eol = src_.size();
      std::string raw = src_.substr(pos_, eol - pos_);
      ++line;
      std::string text = trim(raw);
      if (starts_constraint(text)) {
        line_ = line;
        line_start_ = pos_;
        return;
      }
      int col = static_cast<int>(raw.find_first_not_of(" \t")) + 1;
      if (!text.empty() && text[0] == '{')
        fail(line, col,
             "sub-models ({ A, B } @ n) are not supported; use covering(S, strength: n) on the "
             "whole space");
      if (!text.empty() && text[0] != '#') parameter(raw, line, col);
      pos_ = eol + (eol < src_.size() ? 1 : 0);
    }
    line_ = line + 1;
    line_start_ = pos_;
  }

  // A constraint line opens with '[' or '(', or with IF / NOT before one of those (parameter
  // lines may also begin with those words, but then a ':' follows the name).
  static bool starts_constraint(const std::string& text) {
    size_t i = 0;
    for (int words = 0; words < 3; ++words) {
      if (i < text.size() && (text[i] == '[' || text[i] == '(')) return true;
      size_t end = i;
      while (end < text.size() && std::isalpha(static_cast<unsigned char>(text[end]))) ++end;
      std::string word = upper(text.substr(i, end - i));
      if (word != "IF" && word != "NOT") return false;
      i = end;
      while (i < text.size() && (text[i] == ' ' || text[i] == '\t')) ++i;
      if (i == end) return false;
    }
    return false;
  }

  void parameter(const std::string& raw, int line, int col) {
    size_t colon = raw.find(':');
    if (colon == std::string::npos) fail(line, col, "expected 'Name: value1, value2, ...'");
    Factor f;
    f.name = trim(raw.substr(0, colon));
    if (f.name.empty()) fail(line, col, "the parameter has no name before ':'");
    if (space_.find_factor(f.name) >= 0)
      fail(line, col, "parameter '" + f.name + "' is declared twice");
    bool numeric = true;
    size_t start = colon + 1;
    while (start <= raw.size()) {
      size_t comma = raw.find(',', start);
      if (comma == std::string::npos) comma = raw.size();
      std::string value = trim(raw.substr(start, comma - start));
      int vcol = static_cast<int>(start) + 1;
      size_t bar = value.find('|');
      if (bar != std::string::npos)
        value = trim(value.substr(0, bar));         // aliases: the first names it
      if (!value.empty() && value.back() == ')') {  // weight: "value (3)"
        size_t open = value.rfind('(');
        if (open != std::string::npos) value = trim(value.substr(0, open));
      }
      if (!value.empty() && value[0] == '~') value = trim(value.substr(1));  // negative value mark
      if (value.empty()) fail(line, vcol, "empty value in parameter '" + f.name + "'");
      if (f.find(value) >= 0)
        fail(line, vcol, "value '" + value + "' appears twice in parameter '" + f.name + "'");
      double x = 0;
      numeric = numeric && parse_number(value, x);
      f.levels.push_back({value, std::nullopt});
      start = comma + 1;
    }
    if (numeric)
      for (Level& l : f.levels) {
        double x = 0;
        parse_number(l.name, x);
        l.number = x;
      }
    space_.factors.push_back(f);
  }

  // Tokens of the constraint section, with line and column.
  const Token& peek() {
    if (!have_) next_ = lex(), have_ = true;
    return next_;
  }
  Token take() {
    peek();
    have_ = false;
    last_end_ = next_.end;
    return next_;
  }
  bool accept_word(const std::string& w) {
    if (peek().kind == Token::Kind::Word && peek().text == w) return take(), true;
    return false;
  }
  Token expect_punct(const std::string& p, const std::string& context) {
    if (peek().kind != Token::Kind::Punct || peek().text != p)
      fail(peek(), "expected '" + p + "' " + context + near(peek()));
    return take();
  }
  static std::string near(const Token& t) {
    return t.kind == Token::Kind::End
               ? " at end of file"
               : " near '" + (t.kind == Token::Kind::Param ? "[" + t.text + "]" : t.text) + "'";
  }

  void advance() {
    if (src_[pos_] == '\n') ++line_, line_start_ = pos_ + 1;
    ++pos_;
  }

  Token lex() {
    while (pos_ < src_.size()) {
      char c = src_[pos_];
      if (c == '#') {
        while (pos_ < src_.size() && src_[pos_] != '\n') ++pos_;
      } else if (std::isspace(static_cast<unsigned char>(c))) {
        advance();
      } else {
        break;
      }
    }
    Token t;
    t.line = line_;
    t.col = static_cast<int>(pos_ - line_start_) + 1;
    t.begin = pos_;
    if (pos_ >= src_.size()) return t.end = pos_, t;
    char c = src_[pos_];
    if (c == '[') {
      size_t close = src_.find(']', pos_);
      if (close == std::string::npos || src_.find('\n', pos_) < close)
        fail(t, "unclosed '[' in a parameter name");
      t.kind = Token::Kind::Param;
      t.text = trim(src_.substr(pos_ + 1, close - pos_ - 1));
      pos_ = close + 1;
    } else if (c == '"') {
      size_t close = src_.find('"', pos_ + 1);
      if (close == std::string::npos || src_.find('\n', pos_) < close) fail(t, "unclosed string");
      t.kind = Token::Kind::String;
      t.text = src_.substr(pos_ + 1, close - pos_ - 1);
      pos_ = close + 1;
    } else if (std::isdigit(static_cast<unsigned char>(c)) || c == '-' || c == '.') {
      size_t end = pos_ + 1;
      while (end < src_.size() &&
             (std::isalnum(static_cast<unsigned char>(src_[end])) || src_[end] == '.'))
        ++end;
      t.kind = Token::Kind::Number;
      t.text = src_.substr(pos_, end - pos_);
      double x;
      if (!parse_number(t.text, x)) fail(t, "'" + t.text + "' is not a number");
      pos_ = end;
    } else if (std::isalpha(static_cast<unsigned char>(c))) {
      size_t end = pos_;
      while (end < src_.size() && std::isalpha(static_cast<unsigned char>(src_[end]))) ++end;
      t.kind = Token::Kind::Word;
      t.text = upper(src_.substr(pos_, end - pos_));
      pos_ = end;
    } else if (c == '<' || c == '>' || c == '=') {
      size_t len =
          (pos_ + 1 < src_.size() && (src_[pos_ + 1] == '=' || (c == '<' && src_[pos_ + 1] == '>')))
              ? 2
              : 1;
      t.kind = Token::Kind::Op;
      t.text = src_.substr(pos_, len);
      pos_ += len;
    } else if (std::string("(){},;").find(c) != std::string::npos) {
      t.kind = Token::Kind::Punct;
      t.text = std::string(1, c);
      ++pos_;
    } else {
      fail(t, std::string("unexpected character '") + c + "'");
    }
    t.end = pos_;
    return t;
  }

  // constraint := 'IF' predicate 'THEN' predicate [ 'ELSE' predicate ] ';' | predicate ';'
  Constraint constraint() {
    size_t begin = peek().begin;
    Constraint c;
    if (accept_word("IF")) {
      Constraint cond = predicate();
      if (!accept_word("THEN")) fail(peek(), "expected THEN after the IF condition" + near(peek()));
      Constraint then = predicate();
      c = combine(Constraint::Kind::Implies, cond, then);
      if (accept_word("ELSE")) {
        Constraint otherwise = combine(Constraint::Kind::Implies, negate(cond), predicate());
        c = combine(Constraint::Kind::And, c, otherwise);
      }
    } else {
      c = predicate();
    }
    expect_punct(";", "at the end of the constraint");
    c.source = trim(src_.substr(begin, last_end_ - begin - 1));
    return c;
  }

  // predicate := conjunction { 'OR' conjunction }
  Constraint predicate() {
    Constraint c = conjunction();
    while (accept_word("OR")) c = combine(Constraint::Kind::Or, c, conjunction());
    return c;
  }

  // conjunction := clause { 'AND' clause }
  Constraint conjunction() {
    Constraint c = clause();
    while (accept_word("AND")) c = combine(Constraint::Kind::And, c, clause());
    return c;
  }

  // clause := 'NOT' clause | '(' predicate ')' | term
  Constraint clause() {
    if (accept_word("NOT")) return negate(clause());
    if (peek().kind == Token::Kind::Punct && peek().text == "(") {
      take();
      Constraint c = predicate();
      expect_punct(")", "to close '('");
      return c;
    }
    return term();
  }

  // term := Param relation (value | Param) | Param ['NOT'] 'IN' '{' value { ',' value } '}'
  Constraint term() {
    size_t begin = peek().begin;
    Token p = take();
    if (p.kind != Token::Kind::Param) fail(p, "expected a parameter in [brackets]" + near(p));
    int f = factor_index(p);
    Constraint c;
    if (peek().kind == Token::Kind::Word && (peek().text == "IN" || peek().text == "NOT")) {
      bool negated = accept_word("NOT");
      if (!accept_word("IN")) fail(peek(), "expected IN after NOT" + near(peek()));
      c.kind = Constraint::Kind::In;
      c.lhs = factor_term(f);
      expect_punct("{", "after IN");
      c.set.push_back(value(f));
      while (peek().kind == Token::Kind::Punct && peek().text == ",") {
        take();
        c.set.push_back(value(f));
      }
      expect_punct("}", "to close the value set");
      c.source = src_.substr(begin, last_end_ - begin);
      return negated ? negate(c) : c;
    }
    if (peek().kind == Token::Kind::Word && peek().text == "LIKE")
      fail(peek(), "LIKE patterns are not supported; list the values with IN {...}");
    Token op = take();
    if (op.kind != Token::Kind::Op || op.text == "==")
      fail(op, "expected a relation (= <> < <= > >=) or IN" + near(op));
    c.kind = Constraint::Kind::Compare;
    c.cmp = op.text == "="    ? CmpOp::Eq
            : op.text == "<>" ? CmpOp::Ne
            : op.text == "<"  ? CmpOp::Lt
            : op.text == "<=" ? CmpOp::Le
            : op.text == ">"  ? CmpOp::Gt
                              : CmpOp::Ge;
    c.lhs = factor_term(f);
    if (peek().kind == Token::Kind::Param) {
      c.rhs = factor_term(factor_index(take()));
    } else {
      c.rhs = value(f);
    }
    c.source = src_.substr(begin, last_end_ - begin);
    return c;
  }

  // value := "string" | number — resolved to a level of factor f.
  Term value(int f) {
    Token v = take();
    if (v.kind != Token::Kind::String && v.kind != Token::Kind::Number)
      fail(v, "expected a value (\"text\" or a number)" + near(v));
    const Factor& factor = space_.factors[f];
    Term t;
    if (v.kind == Token::Kind::Number && factor.levels.front().number) {
      t.kind = Term::Kind::Number;
      t.text = v.text;
      t.number = std::stod(v.text);
      return t;
    }
    std::vector<std::string> names;
    for (const Level& l : factor.levels) {
      names.push_back(l.name);
      if (upper(l.name) == upper(v.text)) {
        t.kind = Term::Kind::Level;
        t.text = l.name;
        return t;
      }
    }
    fail(v, "'" + v.text + "' is not a value of parameter [" + factor.name + "]" +
                did_you_mean(v.text, names));
  }

  int factor_index(const Token& p) {
    int f = space_.find_factor(p.text);
    if (f >= 0) return f;
    std::vector<std::string> names;
    for (const Factor& factor : space_.factors) names.push_back(factor.name);
    std::string best = closest_name(p.text, names);
    fail(p, "unknown parameter [" + p.text + "]" +
                (best.empty() ? "" : " (did you mean [" + best + "]?)"));
  }

  static Term factor_term(int f) {
    Term t;
    t.kind = Term::Kind::Factor;
    t.factor = f;
    return t;
  }
  static Constraint combine(Constraint::Kind kind, const Constraint& a, const Constraint& b) {
    Constraint c;
    c.kind = kind;
    c.kids = {a, b};
    return c;
  }
  static Constraint negate(const Constraint& a) {
    Constraint c;
    c.kind = Constraint::Kind::Not;
    c.kids = {a};
    return c;
  }

  const std::string& src_;
  std::string file_;
  Space space_;
  size_t pos_ = 0, line_start_ = 0, last_end_ = 0;
  int line_ = 1;
  Token next_;
  bool have_ = false;
};

}  // namespace

Space parse_pict(const std::string& text, const std::string& filename) {
  return Parser(text, filename).parse();
}

Space read_pict(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw DesignError("'" + path + "' is a directory, not a PICT model file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw DesignError(path + ": cannot read the PICT model file");
  std::stringstream text;
  text << in.rdbuf();
  return parse_pict(text.str(), path);
}

}  // namespace tess::design
