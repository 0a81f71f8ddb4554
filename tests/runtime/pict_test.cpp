// PICT model files: parameters with PICT's value decorations, constraints, and positioned errors.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "design_checker.hpp"
#include "tess/design/basic.hpp"
#include "tess/design/covering.hpp"
#include "tess/design/pict.hpp"

using namespace tess::design;
using namespace tess::design::testing;

namespace {

const char* kModel =
    "# a disk-format model\n"
    "Type:          Primary, Logical, Single, Span\n"
    "Size:          10, 100, 500, 1000\n"
    "Format method: Quick | Fast, Slow (2)\n"
    "File system:   FAT, FAT32, NTFS, ~Broken\n"
    "\n"
    "IF [File system] = \"FAT\" THEN [Size] <= 100;\n"
    "IF [Type] IN {\"Span\", \"single\"}\n"
    "  THEN [File system] <> \"FAT32\" ELSE [Format method] = \"quick\";\n"
    "NOT ([Type] = \"Logical\" AND [Size] > 500);\n"
    "[File system] NOT IN {\"Broken\"} OR [Type] = [Type];\n";

std::string error_of(const std::string& text) {
  try {
    parse_pict(text, "m.pict");
  } catch (const DesignError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Pict, ReadsParametersAndDecorations) {
  Space s = parse_pict(kModel, "disk.pict");
  EXPECT_EQ(s.name, "disk");
  ASSERT_EQ(s.factors.size(), 4u);
  EXPECT_EQ(s.factors[2].name, "Format method");
  EXPECT_EQ(s.factors[2].levels[0].name, "Quick");
  EXPECT_EQ(s.factors[2].levels[1].name, "Slow");
  EXPECT_EQ(s.factors[3].levels[3].name, "Broken");
  ASSERT_TRUE(s.factors[1].levels[2].number.has_value());
  EXPECT_DOUBLE_EQ(*s.factors[1].levels[2].number, 500);
  EXPECT_FALSE(s.factors[0].levels[0].number.has_value());
  ASSERT_EQ(s.constraints.size(), 4u);
  EXPECT_EQ(s.constraints[0].source, "IF [File system] = \"FAT\" THEN [Size] <= 100");
}

TEST(Pict, ConstraintsMeanWhatPictMeans) {
  Space s = parse_pict(kModel);
  auto row = [&](const char* type, const char* size, const char* method, const char* fs) {
    Tuple t{s.factors[0].find(type), s.factors[1].find(size), s.factors[2].find(method),
            s.factors[3].find(fs)};
    return s.valid(t);
  };
  EXPECT_TRUE(row("Primary", "100", "Quick", "FAT"));
  EXPECT_FALSE(row("Primary", "500", "Quick", "FAT"));  // FAT needs Size <= 100
  EXPECT_FALSE(row("Span", "10", "Quick", "FAT32"));    // Span excludes FAT32
  EXPECT_FALSE(row("Primary", "10", "Slow", "NTFS"));   // ELSE: Quick only
  EXPECT_TRUE(row("Single", "10", "Slow", "NTFS"));     // matched case-insensitively
  EXPECT_FALSE(row("Logical", "1000", "Quick", "NTFS"));
  EXPECT_TRUE(row("Logical", "500", "Quick", "NTFS"));
  EXPECT_TRUE(row("Span", "10", "Slow", "Broken"));  // [Type] = [Type] holds
  Design d = covering(s, {});
  EXPECT_TRUE(covers(d, 2, true));
}

TEST(Pict, ErrorsGiveLineAndColumn) {
  EXPECT_EQ(error_of("A: x, y\nB: 1, 2\nIF [C] = 1 THEN [B] = 2;\n"),
            "m.pict:3:4: unknown parameter [C]");
  EXPECT_EQ(error_of("Color: red, green\nShape: box\n[Colour] = \"red\";\n"),
            "m.pict:3:1: unknown parameter [Colour] (did you mean [Color]?)");
  EXPECT_EQ(error_of("Color: red, green\n[Color] = \"gren\";\n"),
            "m.pict:2:11: 'gren' is not a value of parameter [Color] (did you mean 'green'?)");
  EXPECT_EQ(error_of("Color: red, green\n[Color] = \"red\"\n"),
            "m.pict:3:1: expected ';' at the end of the constraint at end of file");
  EXPECT_EQ(error_of("Color red green\n"), "m.pict:1:1: expected 'Name: value1, value2, ...'");
  EXPECT_EQ(error_of("A: x, , y\n"), "m.pict:1:6: empty value in parameter 'A'");
  EXPECT_EQ(error_of("A: x\nIF [A] = \"x\" [A] = \"x\";\n"),
            "m.pict:2:14: expected THEN after the IF condition near '[A]'");
  EXPECT_EQ(error_of("A: x\n[A] LIKE \"x*\";\n"),
            "m.pict:2:5: LIKE patterns are not supported; list the values with IN {...}");
  EXPECT_EQ(error_of("A: x\n{ A } @ 2\n"),
            "m.pict:2:1: sub-models ({ A, B } @ n) are not supported; use covering(S, strength: n) "
            "on the whole space");
  EXPECT_NE(error_of("A: x, x\n"), "");
}

TEST(Pict, ReadsFiles) {
  std::string path = (std::filesystem::temp_directory_path() / "tess_pict_test.txt").string();
  {
    std::ofstream out(path);
    out << kModel;
  }
  EXPECT_EQ(read_pict(path).factors.size(), 4u);
  std::filesystem::remove(path);
  EXPECT_THROW(read_pict("/nonexistent/model.pict"), DesignError);
}
