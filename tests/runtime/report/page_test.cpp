// Page and CSV: text is escaped, absolute paths become relative to the page, movies get a
// player, CSV quoting survives a round trip, and ragged tables are rejected.
#include "tess/report/page.hpp"

#include <gtest/gtest.h>

#include "image_check.hpp"
#include "tess/report/csv.hpp"

namespace tess::report {
namespace {

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

TEST(Page, EscapesText) {
  Page p("a <b> & \"c\"");
  p.paragraph("x < y && z > 'w'");
  p.table({"k<"}, {{"<script>"}});
  const std::string h = p.html("/r");
  EXPECT_TRUE(contains(h, "<title>a &lt;b&gt; &amp; &quot;c&quot;</title>"));
  EXPECT_TRUE(contains(h, "<p>x &lt; y &amp;&amp; z &gt; &#39;w&#39;</p>"));
  EXPECT_TRUE(contains(h, "<th>k&lt;</th>"));
  EXPECT_TRUE(contains(h, "<td>&lt;script&gt;</td>"));
  EXPECT_FALSE(contains(h, "<script>"));
}

TEST(Page, ImagePathsAreRelativeToThePage) {
  Page p("r");
  p.image("/out/run/plots/success.png", "ID & OOD");
  p.image("plots/grid.png");
  p.table({"a"}, {{"1"}}, "/out/run/tables/t.csv");
  const std::string h = p.html("/out/run");
  EXPECT_TRUE(contains(h, "<img src=\"plots/success.png\""));
  EXPECT_TRUE(contains(h, "<figcaption>ID &amp; OOD</figcaption>"));
  EXPECT_TRUE(contains(h, "<img src=\"plots/grid.png\""));
  EXPECT_TRUE(contains(h, "<a href=\"tables/t.csv\">t.csv</a>"));
  EXPECT_FALSE(contains(h, "/out/run"));
  Page q("r");
  q.image("/out/other/a b.png");
  EXPECT_TRUE(contains(q.html("/out/run"), "src=\"../other/a%20b.png\""));
}

TEST(Page, MoviesGetAPlayer) {
  Page p("r");
  p.links({{"cube, trial 0", "videos/cube_0.mp4"}, {"log", "log.txt"}});
  const std::string h = p.html("/r");
  EXPECT_TRUE(contains(h, "<video controls preload=\"none\" src=\"videos/cube_0.mp4\"></video>"));
  EXPECT_TRUE(contains(h, "<a href=\"log.txt\">log</a>"));
  EXPECT_EQ(h.find("<video"), h.rfind("<video"));
}

TEST(Page, RejectsRaggedTablesAndBadHeadings) {
  Page p("r");
  EXPECT_EQ(test::invalid_message([&] {
              p.table({"a", "b"}, {{"1", "2"}, {"3"}});
            }),
            "Page::table: row 1 has 1 cells, the header has 2");
  EXPECT_NE(test::invalid_message([&] { p.heading("x", 1); }), "");
}

TEST(Page, WritesTheFileAtomically) {
  const auto dir = test::scratch_dir();
  Page p("r");
  p.image((dir / "plot.png").string());
  p.write((dir / "index.html").string());
  const std::string h = test::read_bytes(dir / "index.html");
  EXPECT_TRUE(contains(h, "src=\"plot.png\""));
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir),
                          std::filesystem::directory_iterator()),
            1);
}

TEST(Csv, QuotingRoundTrips) {
  const auto dir = test::scratch_dir();
  const std::vector<std::string> header = {"set", "note", "success"};
  const std::vector<std::vector<std::string>> rows = {
      {"orth 16", "plain", "78.2"},
      {"a,b", "say \"hi\"", ""},
      {"two\nlines", " padded ", "1"},
  };
  const std::string path = (dir / "t.csv").string();
  write_csv(path, header, rows);
  EXPECT_EQ(csv_line(rows[1]), "\"a,b\",\"say \"\"hi\"\"\",");
  const CsvTable t = read_csv(path);
  EXPECT_EQ(t.header, header);
  EXPECT_EQ(t.rows, rows);
  EXPECT_EQ(t.column("success"), 2);
  EXPECT_EQ(test::invalid_message([&] { t.column("sem"); }),
            path + ": no column 'sem' (columns: set, note, success)");
}

TEST(Csv, RejectsRaggedRowsAndBrokenFiles) {
  const auto dir = test::scratch_dir();
  const std::string path = (dir / "t.csv").string();
  EXPECT_EQ(test::invalid_message([&] {
              write_csv(path, {"a", "b"}, {{"1"}});
            }),
            "write_csv '" + path + "': row 0 has 1 cells, the header has 2");
  EXPECT_FALSE(std::filesystem::exists(path));
  {
    std::ofstream out(path);
    out << "a,b\n\"1,2\n";
  }
  try {
    read_csv(path);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), path + ":2: unterminated quote");
  }
}

}  // namespace
}  // namespace tess::report
