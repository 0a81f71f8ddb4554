// Lexer: token kinds, positions, line breaks and malformed input.
#include "tess/lang/lexer.hpp"

#include <gtest/gtest.h>

namespace tess::lang {
namespace {

std::vector<Token> tokens(const std::string& text) {
  static std::vector<std::unique_ptr<Source>> keep;  // tokens view into the source
  keep.push_back(std::make_unique<Source>("t", text));
  return lex(*keep.back());
}

TEST(Lexer, KindsAndText) {
  auto t = tokens("let x = 1..4 => 2.5e3 \"s\" // != <= #c\n");
  std::vector<Tok> kinds = {Tok::Let,   Tok::Ident,  Tok::Eq,    Tok::Int,    Tok::DotDot,
                            Tok::Int,   Tok::Arrow,  Tok::Float, Tok::String, Tok::SlashSlash,
                            Tok::NotEq, Tok::LessEq, Tok::End};
  ASSERT_EQ(t.size(), kinds.size());
  for (size_t i = 0; i < kinds.size(); ++i) EXPECT_EQ(t[i].kind, kinds[i]) << i;
  EXPECT_EQ(t[1].text, "x");
  EXPECT_EQ(t[7].text, "2.5e3");
  EXPECT_EQ(t[8].text, "s");
}

TEST(Lexer, PositionsAndNewlines) {
  auto t = tokens("a\n  b c");
  EXPECT_EQ(t[0].line, 1);
  EXPECT_EQ(t[1].line, 2);
  EXPECT_EQ(t[1].col, 3);
  EXPECT_TRUE(t[1].newline_before);
  EXPECT_FALSE(t[2].newline_before);
}

TEST(Lexer, InterpolationKeepsNestedQuotes) {
  auto t = tokens("\"a ${f(\"}\")} b\" x");
  ASSERT_EQ(t[0].kind, Tok::String);
  EXPECT_EQ(t[0].text, "a ${f(\"}\")} b");
  EXPECT_EQ(t[1].kind, Tok::Ident);
}

TEST(Lexer, Errors) {
  EXPECT_EQ(tokens("\"open")[0].kind, Tok::Error);
  EXPECT_EQ(tokens("12ab")[0].kind, Tok::Error);
  EXPECT_EQ(tokens("@")[0].kind, Tok::Error);
}

TEST(Lexer, IncompleteInput) {
  EXPECT_TRUE(input_incomplete("f(1,\n"));
  EXPECT_TRUE(input_incomplete("fn f() {\n"));
  EXPECT_FALSE(input_incomplete("f(1)\n"));
  EXPECT_FALSE(input_incomplete("\"open\n"));  // an error to report, not more input
}

TEST(Unescape, EveryEscapeOfTheReference) {
  Unescaped u = unescape(R"(a\n\t\r\\\"\$\0z)");
  EXPECT_EQ(u.text, std::string("a\n\t\r\\\"$\0z", 9));
  EXPECT_EQ(u.bad, std::string::npos);
  EXPECT_EQ(unescape("${x}").text, "${x}");  // interpolation is the parser's business
  EXPECT_EQ(unescape("").text, "");
}

TEST(Unescape, AnUnknownEscapeIsFoundAtItsBackslash) {
  EXPECT_EQ(unescape(R"(ab\qc)").bad, 2u);
  EXPECT_EQ(unescape(R"(\n\x)").bad, 2u);
  EXPECT_EQ(unescape("a\\").bad, 1u);  // a lone backslash at the end
}

}  // namespace
}  // namespace tess::lang
