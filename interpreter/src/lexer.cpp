// Lexer. Strings are kept raw: the parser reads their escapes with unescape() (at the end of this
// file) and parses their ${...} parts, which it needs to do anyway.
#include "tess/lang/lexer.hpp"

#include <cctype>
#include <optional>
#include <unordered_map>

namespace tess::lang {

const char* tok_name(Tok t) {
  switch (t) {
    case Tok::End:
      return "end of file";
    case Tok::Error:
      return "error";
    case Tok::Ident:
      return "a name";
    case Tok::Int:
      return "an integer";
    case Tok::Float:
      return "a number";
    case Tok::String:
      return "a string";
    case Tok::Let:
      return "'let'";
    case Tok::Var:
      return "'var'";
    case Tok::Fn:
      return "'fn'";
    case Tok::If:
      return "'if'";
    case Tok::Else:
      return "'else'";
    case Tok::For:
      return "'for'";
    case Tok::In:
      return "'in'";
    case Tok::While:
      return "'while'";
    case Tok::Break:
      return "'break'";
    case Tok::Continue:
      return "'continue'";
    case Tok::Return:
      return "'return'";
    case Tok::And:
      return "'and'";
    case Tok::Or:
      return "'or'";
    case Tok::Not:
      return "'not'";
    case Tok::True:
      return "'true'";
    case Tok::False:
      return "'false'";
    case Tok::Nil:
      return "'nil'";
    case Tok::Import:
      return "'import'";
    case Tok::As:
      return "'as'";
    case Tok::Space:
      return "'space'";
    case Tok::Require:
      return "'require'";
    case Tok::LParen:
      return "'('";
    case Tok::RParen:
      return "')'";
    case Tok::LBracket:
      return "'['";
    case Tok::RBracket:
      return "']'";
    case Tok::LBrace:
      return "'{'";
    case Tok::RBrace:
      return "'}'";
    case Tok::Comma:
      return "','";
    case Tok::Colon:
      return "':'";
    case Tok::Semicolon:
      return "';'";
    case Tok::Dot:
      return "'.'";
    case Tok::DotDot:
      return "'..'";
    case Tok::Plus:
      return "'+'";
    case Tok::Minus:
      return "'-'";
    case Tok::Star:
      return "'*'";
    case Tok::Slash:
      return "'/'";
    case Tok::SlashSlash:
      return "'//'";
    case Tok::Percent:
      return "'%'";
    case Tok::Eq:
      return "'='";
    case Tok::EqEq:
      return "'=='";
    case Tok::NotEq:
      return "'!='";
    case Tok::Less:
      return "'<'";
    case Tok::LessEq:
      return "'<='";
    case Tok::Greater:
      return "'>'";
    case Tok::GreaterEq:
      return "'>='";
    case Tok::Arrow:
      return "'=>'";
    case Tok::Pipe:
      return "'|'";
    case Tok::Amp:
      return "'&'";
  }
  return "?";
}

namespace {

const std::unordered_map<std::string_view, Tok>& keywords() {
  static const std::unordered_map<std::string_view, Tok> k = {
      {"let", Tok::Let},        {"var", Tok::Var},
      {"fn", Tok::Fn},          {"if", Tok::If},
      {"else", Tok::Else},      {"for", Tok::For},
      {"in", Tok::In},          {"while", Tok::While},
      {"break", Tok::Break},    {"continue", Tok::Continue},
      {"return", Tok::Return},  {"and", Tok::And},
      {"or", Tok::Or},          {"not", Tok::Not},
      {"true", Tok::True},      {"false", Tok::False},
      {"nil", Tok::Nil},        {"import", Tok::Import},
      {"as", Tok::As},          {"space", Tok::Space},
      {"require", Tok::Require}};
  return k;
}

bool ident_start(char c) { return std::isalpha(static_cast<unsigned char>(c)) || c == '_'; }
bool ident_char(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }

class Lexer {
 public:
  Lexer(const std::string& text, size_t begin, size_t end, int line, int col)
      : s_(text), i_(begin), end_(std::min(end, text.size())), line_(line), col_(col) {}

  std::vector<Token> run() {
    std::vector<Token> out;
    bool newline = true;
    for (;;) {
      newline = skip_space() || newline;
      Token t;
      t.line = line_;
      t.col = col_;
      t.offset = i_;
      t.newline_before = newline;
      newline = false;
      if (i_ >= end_) {
        t.kind = Tok::End;
        out.push_back(t);
        return out;
      }
      scan(t);
      out.push_back(t);
    }
  }

 private:
  char peek(size_t k = 0) const { return i_ + k < end_ ? s_[i_ + k] : '\0'; }
  void advance() {
    if (s_[i_] == '\n') {
      ++line_;
      col_ = 1;
    } else {
      ++col_;
    }
    ++i_;
  }

  // Skips blanks and comments; says whether a line break was crossed.
  bool skip_space() {
    bool newline = false;
    while (i_ < end_) {
      char c = s_[i_];
      if (c == '\n') {
        newline = true;
        advance();
      } else if (c == ' ' || c == '\t' || c == '\r')
        advance();
      else if (c == '#') {
        while (i_ < end_ && s_[i_] != '\n') advance();
      } else
        break;
    }
    return newline;
  }

  void error(Token& t, const char* message) {
    t.kind = Tok::Error;
    t.text = message;
  }

  void scan(Token& t) {
    size_t start = i_;
    char c = peek();
    if (ident_start(c)) {
      while (ident_char(peek())) advance();
      t.text = std::string_view(s_).substr(start, i_ - start);
      auto k = keywords().find(t.text);
      t.kind = k == keywords().end() ? Tok::Ident : k->second;
      return;
    }
    if (std::isdigit(static_cast<unsigned char>(c))) return number(t, start);
    if (c == '"') return string(t);
    advance();
    auto two = [&](char next, Tok yes, Tok no) {
      if (peek() == next) {
        advance();
        t.kind = yes;
      } else
        t.kind = no;
    };
    switch (c) {
      case '(':
        t.kind = Tok::LParen;
        break;
      case ')':
        t.kind = Tok::RParen;
        break;
      case '[':
        t.kind = Tok::LBracket;
        break;
      case ']':
        t.kind = Tok::RBracket;
        break;
      case '{':
        t.kind = Tok::LBrace;
        break;
      case '}':
        t.kind = Tok::RBrace;
        break;
      case ',':
        t.kind = Tok::Comma;
        break;
      case ':':
        t.kind = Tok::Colon;
        break;
      case ';':
        t.kind = Tok::Semicolon;
        break;
      case '+':
        t.kind = Tok::Plus;
        break;
      case '-':
        t.kind = Tok::Minus;
        break;
      case '*':
        t.kind = Tok::Star;
        break;
      case '%':
        t.kind = Tok::Percent;
        break;
      case '|':
        t.kind = Tok::Pipe;
        break;
      case '&':
        t.kind = Tok::Amp;
        break;
      case '.':
        two('.', Tok::DotDot, Tok::Dot);
        break;
      case '/':
        two('/', Tok::SlashSlash, Tok::Slash);
        break;
      case '<':
        two('=', Tok::LessEq, Tok::Less);
        break;
      case '>':
        two('=', Tok::GreaterEq, Tok::Greater);
        break;
      case '=':
        if (peek() == '=') {
          advance();
          t.kind = Tok::EqEq;
        } else if (peek() == '>') {
          advance();
          t.kind = Tok::Arrow;
        } else
          t.kind = Tok::Eq;
        break;
      case '!':
        if (peek() == '=') {
          advance();
          t.kind = Tok::NotEq;
        } else
          error(t, "unexpected character '!' (use 'not' for negation)");
        break;
      default:
        error(t, "unexpected character");
        break;
    }
    if (t.kind != Tok::Error) t.text = std::string_view(s_).substr(start, i_ - start);
  }

  void number(Token& t, size_t start) {
    bool is_float = false;
    auto digits = [&] {
      while (std::isdigit(static_cast<unsigned char>(peek())) || peek() == '_') advance();
    };
    digits();
    // "1..4" is a range, not the float "1." followed by ".4".
    if (peek() == '.' && std::isdigit(static_cast<unsigned char>(peek(1)))) {
      is_float = true;
      advance();
      digits();
    }
    if (peek() == 'e' || peek() == 'E') {
      size_t k = 1;
      if (peek(k) == '+' || peek(k) == '-') ++k;
      if (std::isdigit(static_cast<unsigned char>(peek(k)))) {
        is_float = true;
        for (size_t j = 0; j < k; ++j) advance();
        digits();
      }
    }
    if (ident_char(peek())) {
      while (ident_char(peek())) advance();
      return error(t, "malformed number");
    }
    t.kind = is_float ? Tok::Float : Tok::Int;
    t.text = std::string_view(s_).substr(start, i_ - start);
  }

  void string(Token& t) {
    advance();  // opening quote
    size_t start = i_;
    int depth = 0;  // inside ${ ... } a quote does not end the string
    while (i_ < end_) {
      char c = peek();
      if (c == '\\') {
        advance();
        if (i_ < end_) advance();
        continue;
      }
      if (c == '$' && peek(1) == '{') {
        advance();
        advance();
        ++depth;
        continue;
      }
      if (depth > 0 && c == '{') {
        ++depth;
        advance();
        continue;
      }
      if (depth > 0 && c == '}') {
        --depth;
        advance();
        continue;
      }
      if (depth > 0 && c == '"') {
        skip_nested_string();
        continue;
      }
      if (c == '"') break;
      if (c == '\n' && depth == 0) break;
      advance();
    }
    if (peek() != '"') return error(t, "unterminated string");
    t.kind = Tok::String;
    t.text = std::string_view(s_).substr(start, i_ - start);
    advance();  // closing quote
  }

  void skip_nested_string() {
    advance();
    while (i_ < end_ && peek() != '"' && peek() != '\n') {
      if (peek() == '\\') advance();
      if (i_ < end_) advance();
    }
    if (peek() == '"') advance();
  }

  const std::string& s_;
  size_t i_, end_;
  int line_, col_;
};

}  // namespace

std::vector<Token> lex(const Source& source, size_t begin, size_t end, int line, int col) {
  return Lexer(source.text, begin, end, line, col).run();
}

namespace {

// What the character after a backslash stands for, or nothing for an unknown escape.
std::optional<char> escaped_char(char e) {
  switch (e) {
    case 'n':
      return '\n';
    case 't':
      return '\t';
    case 'r':
      return '\r';
    case '0':
      return '\0';
    case '\\':
      return '\\';
    case '"':
      return '"';
    case '$':
      return '$';
    default:
      return std::nullopt;
  }
}

}  // namespace

Unescaped unescape(std::string_view raw) {
  Unescaped out;
  for (size_t i = 0; i < raw.size(); ++i) {
    if (raw[i] != '\\') {
      out.text += raw[i];
      continue;
    }
    std::optional<char> c = i + 1 < raw.size() ? escaped_char(raw[i + 1]) : std::nullopt;
    if (!c) {
      out.bad = i;
      return out;
    }
    out.text += *c;
    ++i;
  }
  return out;
}

bool input_incomplete(const std::string& text) {
  Source src("<input>", text);
  int depth = 0;
  for (const Token& t : lex(src)) {
    if (t.kind == Tok::Error) return false;  // strings do not span lines: report it now
    if (t.kind == Tok::LParen || t.kind == Tok::LBracket || t.kind == Tok::LBrace) ++depth;
    if (t.kind == Tok::RParen || t.kind == Tok::RBracket || t.kind == Tok::RBrace) --depth;
  }
  return depth > 0;
}

}  // namespace tess::lang
