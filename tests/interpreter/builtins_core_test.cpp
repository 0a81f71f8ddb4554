// Core builtins that touch files: write() never leaves a temporary file behind.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <sstream>

#include "tess/lang/interpreter.hpp"

namespace tess::lang {
namespace {

namespace fs = std::filesystem;

TEST(Write, ToAFolderIsAnErrorAndLeavesNoTemporaryFile) {
  fs::path dir = fs::temp_directory_path() / ("tess-write-" + std::to_string(::getpid()));
  fs::create_directories(dir / "target");
  Interpreter in;
  std::string message;
  try {
    in.run_text("w.tess", "write(\"" + (dir / "target").string() + "\", \"text\")");
  } catch (const ScriptError& e) {
    message = e.formatted();
  }
  EXPECT_NE(message.find("w.tess:1:6: error: write(): '" + (dir / "target").string() +
                         "' is a directory"),
            std::string::npos)
      << message;
  std::vector<std::string> left;
  for (auto& entry : fs::directory_iterator(dir)) left.push_back(entry.path().filename().string());
  EXPECT_EQ(left, std::vector<std::string>{"target"});
  fs::remove_all(dir);
}

}  // namespace
}  // namespace tess::lang
