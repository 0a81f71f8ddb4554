// The lexer: source text to tokens. A token remembers whether a line break preceded it, which is
// how the parser ends statements without semicolons.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "tess/lang/error.hpp"

namespace tess::lang {

enum class Tok {
  End,
  Error,
  Ident,
  Int,
  Float,
  String,
  // keywords
  Let,
  Var,
  Fn,
  If,
  Else,
  For,
  In,
  While,
  Break,
  Continue,
  Return,
  And,
  Or,
  Not,
  True,
  False,
  Nil,
  Import,
  As,
  Space,
  Require,
  // punctuation and operators
  LParen,
  RParen,
  LBracket,
  RBracket,
  LBrace,
  RBrace,
  Comma,
  Colon,
  Semicolon,
  Dot,
  DotDot,
  Plus,
  Minus,
  Star,
  Slash,
  SlashSlash,
  Percent,
  Eq,
  EqEq,
  NotEq,
  Less,
  LessEq,
  Greater,
  GreaterEq,
  Arrow,
  Pipe,
  Amp,
};

const char* tok_name(Tok t);

struct Token {
  Tok kind = Tok::End;
  std::string_view text;  // the token as written; for strings, the contents between the quotes
  int line = 1, col = 1;
  size_t offset = 0;  // byte offset of the token's first character
  bool newline_before = false;
};

// Lexes the whole source. Errors become Tok::Error tokens whose text is the message.
std::vector<Token> lex(const Source& source, size_t begin = 0, size_t end = std::string::npos,
                       int line = 1, int col = 1);

// The contents of a string token (or a stretch of them) with the escapes of docs/language.md
// replaced: \n \t \r \\ \" \$ \0. Level names, constraint strings and string literals all
// read escapes through it. `bad` is the offset of the first unknown escape's backslash.
struct Unescaped {
  std::string text;
  size_t bad = std::string::npos;
};
Unescaped unescape(std::string_view raw);

// True when the text leaves a bracket or string open (the REPL keeps reading lines).
bool input_incomplete(const std::string& text);

}  // namespace tess::lang
