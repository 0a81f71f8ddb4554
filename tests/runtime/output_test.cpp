// CSV, JSON and table renderings, and the atomic file write.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "space_fixtures.hpp"
#include "tess/design/basic.hpp"
#include "tess/design/output.hpp"

using namespace tess::design;
using namespace tess::design::testing;

namespace {

Design small() {
  Space s;
  s.name = "S";
  s.factors = {named_factor("obj", {"cube", "milk, carton"}),
               named_factor("cont", {"bin", "mug \"x\""})};
  return design(s, std::vector<Tuple>{{0, 1}, {1, 0}});
}

}  // namespace

TEST(Output, CsvQuotesWhatNeedsIt) {
  EXPECT_EQ(to_csv(small()), "obj,cont\ncube,\"mug \"\"x\"\"\"\n\"milk, carton\",bin\n");
}

TEST(Output, JsonIsEscaped) {
  EXPECT_EQ(to_json(small()),
            "{\"space\": \"S\", \"factors\": [\"obj\", \"cont\"], \"rows\": [\n"
            "  {\"obj\": \"cube\", \"cont\": \"mug \\\"x\\\"\"},\n"
            "  {\"obj\": \"milk, carton\", \"cont\": \"bin\"}\n"
            "], \"notes\": []}\n");
}

TEST(Output, TableIsAligned) {
  Design d = diagonal(ppp());
  EXPECT_EQ(to_table(d),
            "#  obj       cont    button\n"
            "---------------------------\n"
            "0  cross     bin     red\n"
            "1  cube      mug     green\n"
            "2  cylinder  plate   blue\n"
            "3  milk      mug_nh  yellow\n"
            "4 tuples\n");
  EXPECT_NE(to_table(full(ppp()), 2).find("... 62 more\n64 tuples\n"), std::string::npos);
}

TEST(Output, ReportsRender) {
  Space s = ppp();
  std::string shift_text = to_table(shift(diagonal(s), full(s)));
  EXPECT_EQ(shift_text,
            "factor  marginal  compositional  unsupported\n"
            "--------------------------------------------\n"
            "obj        0.000          1.875            0\n"
            "cont       0.000          1.875            0\n"
            "button     0.000          1.875            0\n");
  std::string cov = to_table(coverage(diagonal(s), full(s), 2));
  EXPECT_NE(cov.find("seen count histogram: 0:24 1:36 2:0 3:4"), std::string::npos) << cov;
}

TEST(Output, WriteTextFileReplacesAtomically) {
  std::string path =
      (std::filesystem::temp_directory_path() / "tess_design_output_test.csv").string();
  write_text_file(path, "a\n");
  write_text_file(path, to_csv(small()));
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(), to_csv(small()));
  for (const auto& entry :
       std::filesystem::directory_iterator(std::filesystem::temp_directory_path()))
    EXPECT_EQ(entry.path().string().find(path + ".tmp"), std::string::npos) << entry.path();
  std::filesystem::remove(path);
  EXPECT_THROW(write_text_file("/nonexistent-dir/x.csv", "x"), DesignError);
}
