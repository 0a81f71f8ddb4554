// full, diagonal, explicit designs, set algebra, filter and project.
#include <gtest/gtest.h>

#include "design_checker.hpp"
#include "space_fixtures.hpp"
#include "tess/design/basic.hpp"

using namespace tess::design;
using namespace tess::design::testing;

TEST(DesignBasic, FullEnumeratesInLexicographicOrder) {
  Design d = full(ppp());
  ASSERT_EQ(d.size(), 64u);
  EXPECT_EQ(d.rows.front(), (Tuple{0, 0, 0}));
  EXPECT_EQ(d.rows[1], (Tuple{0, 0, 1}));
  EXPECT_EQ(d.rows.back(), (Tuple{3, 3, 3}));
  EXPECT_TRUE(covers(d, 3, true));
}

TEST(DesignBasic, FullHonoursConstraints) {
  Design d = full(two_stage());
  EXPECT_EQ(d.size(), 4u * 3 * 3 * 2);  // o2 != o1, c2 != c1
  EXPECT_TRUE(rows_ok(d));
  EXPECT_EQ(d.size(), all_valid(two_stage()).size());
}

TEST(DesignBasic, FullRefusesHugeSpaces) {
  try {
    full(grid(std::vector<int>(30, 3)), 1000);
    FAIL();
  } catch (const DesignError& e) {
    EXPECT_NE(std::string(e.what()).find("covering"), std::string::npos);
  }
}

TEST(DesignBasic, DiagonalAndItsErrors) {
  Design d = diagonal(ppp());
  ASSERT_EQ(d.size(), 4u);
  EXPECT_EQ(d.rows[2], (Tuple{2, 2, 2}));
  EXPECT_THROW(diagonal(grid({4, 3})), DesignError);
  Design none = diagonal(two_stage(3, 3));
  EXPECT_EQ(none.size(), 0u);
  ASSERT_EQ(none.notes.size(), 1u);
}

TEST(DesignBasic, ExplicitRowsAreChecked) {
  Space s = ppp();
  Design d = design(
      s, std::vector<std::vector<std::string>>{{"cube", "mug", "red"}, {"milk", "bin", "blue"}});
  EXPECT_EQ(d.rows[0], (Tuple{1, 1, 0}));
  try {
    design(s, std::vector<std::vector<std::string>>{{"cub", "mug", "red"}});
    FAIL();
  } catch (const DesignError& e) {
    EXPECT_STREQ(e.what(), "row 0: 'cub' is not a level of factor 'obj' (did you mean 'cube'?)");
  }
  EXPECT_THROW(design(s, std::vector<Tuple>{{0, 0}}), DesignError);
  EXPECT_THROW(design(s, std::vector<Tuple>{{0, 0, 4}}), DesignError);
  EXPECT_THROW(design(s, std::vector<Tuple>{{0, 0, 0}, {0, 0, 0}}), DesignError);
  try {
    design(two_stage(), std::vector<Tuple>{{1, 0, 1, 2}});
    FAIL();
  } catch (const DesignError& e) {
    EXPECT_STREQ(e.what(), "row 0 (obj1, rec0, obj1, rec2) violates constraint 'o1 != o2'");
  }
}

TEST(DesignBasic, SetAlgebraKeepsOrder) {
  Space s = grid({3, 3});
  Design a = design(s, std::vector<Tuple>{{2, 2}, {0, 1}, {1, 1}});
  Design b = design(s, std::vector<Tuple>{{1, 1}, {0, 0}, {2, 2}});
  EXPECT_EQ(unite(a, b).rows, (std::vector<Tuple>{{2, 2}, {0, 1}, {1, 1}, {0, 0}}));
  EXPECT_EQ(intersect(a, b).rows, (std::vector<Tuple>{{2, 2}, {1, 1}}));
  EXPECT_EQ(subtract(a, b).rows, (std::vector<Tuple>{{0, 1}}));
  EXPECT_EQ(filter(a, [](const Tuple& t) { return t[0] > 0; }).rows,
            (std::vector<Tuple>{{2, 2}, {1, 1}}));
  EXPECT_THROW(unite(a, full(grid({3, 2}))), DesignError);
  EXPECT_EQ(a.at(-1), (Tuple{1, 1}));
  EXPECT_THROW(a.at(3), DesignError);
  EXPECT_TRUE(a.contains({0, 1}));
  EXPECT_FALSE(a.contains({0, 0}));
}

TEST(DesignBasic, ProjectKeepsConstraintsOnKeptFactors) {
  Design d = full(two_stage());
  Design p = project(d, {"o1", "o2", "c2"});
  EXPECT_EQ(p.size(), 4u * 3 * 3);
  ASSERT_EQ(p.space->factors.size(), 3u);
  ASSERT_EQ(p.space->constraints.size(), 1u);  // o1 != o2 survives, c1 != c2 does not
  EXPECT_EQ(p.space->constraints[0].source, "o1 != o2");
  EXPECT_TRUE(rows_ok(p));
  try {
    project(d, {"o1", "c3"});
    FAIL();
  } catch (const DesignError& e) {
    EXPECT_STREQ(e.what(), "project: unknown factor 'c3' (did you mean 'c1'?)");
  }
}

TEST(DesignBasic, BadSpacesAreRejected) {
  Space s = grid({2, 2});
  s.factors[1].name = "f0";
  EXPECT_THROW(full(s), DesignError);
  Space empty = grid({2, 0});
  EXPECT_THROW(full(empty), DesignError);
}
