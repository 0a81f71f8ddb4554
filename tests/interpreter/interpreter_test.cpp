// Files through the Interpreter facade: scripts that cannot be opened (folders, missing files),
// the import search path (TESS_PATH folders, only .tess modules), and positions of errors in
// scripts too deep for the local slots.
#include <gtest/gtest.h>
#include <pthread.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "tess/lang/interpreter.hpp"

namespace tess::lang {
namespace {

namespace fs = std::filesystem;

class Files : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("tess-interp-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  void put(const std::string& name, const std::string& text) const {
    fs::create_directories((dir_ / name).parent_path());
    std::ofstream(dir_ / name) << text;
  }
  fs::path dir_;
};

std::string run_error(Interpreter& in, const std::string& file) {
  try {
    in.run_file(file);
  } catch (const ScriptError& e) {
    return e.formatted();
  }
  return "";
}

TEST_F(Files, AFolderIsNotAScript) {
  Interpreter in;
  EXPECT_EQ(run_error(in, dir_.string()),
            "tessera: error: cannot open '" + dir_.string() + "': it is a directory\n");
  auto diagnostics = in.check_file(dir_.string());
  ASSERT_EQ(diagnostics.size(), 1u);
  EXPECT_EQ(format(diagnostics[0]),
            "tessera: error: cannot open '" + dir_.string() + "': it is a directory\n");
}

TEST_F(Files, AMissingScriptSaysWhy) {
  Interpreter in;
  EXPECT_EQ(run_error(in, path("nope.tess")),
            "tessera: error: cannot open '" + path("nope.tess") + "': No such file or directory\n");
}

TEST_F(Files, ImportsFindTessPathModules) {
  put("lib/shapes.tess", "let sides = 4\n");
  put("lib/nested/more.tess", "let n = 7\n");
  Options o;
  o.module_dirs = {path("lib")};
  Interpreter in(o);
  put("main.tess",
      "import shapes\nimport \"nested/more.tess\"\nassert(shapes.sides + more.n == 11)\n");
  EXPECT_EQ(run_error(in, path("main.tess")), "");
}

TEST_F(Files, ImportsAreTessModulesOnTheSearchPath) {
  put("data.txt", "print(1)\n");
  put("abs.tess", "let x = 1\n");
  Interpreter in;
  put("a.tess", "import \"data.txt\"\n");
  EXPECT_NE(
      run_error(in, path("a.tess"))
          .find("a.tess:1:1: error: cannot import 'data.txt': only .tess modules can be imported"),
      std::string::npos);
  put("b.tess", "import \"" + path("abs.tess") + "\"\n");
  EXPECT_NE(run_error(in, path("b.tess"))
                .find("error: cannot import '" + path("abs.tess") + "': a module path is relative"),
            std::string::npos);
}

// Runs `f` on a thread with a large stack, as the tessera command does.
template <class F>
void on_big_stack(F f) {
  pthread_attr_t attr;
  pthread_attr_init(&attr);
  pthread_attr_setstacksize(&attr, size_t{1} << 30);
  pthread_t thread;
  auto body = [](void* p) -> void* {
    (*static_cast<F*>(p))();
    return nullptr;
  };
  ASSERT_EQ(pthread_create(&thread, &attr, body, &f), 0);
  pthread_join(thread, nullptr);
  pthread_attr_destroy(&attr);
}

TEST(Slots, ManyNestedLoopsOverflowWithAPosition) {
  std::string code;
  const int depth = 200000;
  for (int i = 0; i < depth; ++i) code += "for x in 1..1 {\n";
  code += std::string(depth, '}') + "\n";
  std::string message;
  on_big_stack([&] {
    Interpreter in;
    try {
      in.run_text("deep.tess", code);
    } catch (const ScriptError& e) {
      message = e.formatted();
    }
  });
  EXPECT_EQ(message.rfind("deep.tess:", 0), 0u) << message.substr(0, 200);
  EXPECT_NE(message.find("stack overflow"), std::string::npos) << message.substr(0, 200);
}

}  // namespace
}  // namespace tess::lang
