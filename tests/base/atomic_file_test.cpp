// Atomic writes: the file appears whole, and no failure leaves a temporary behind.
#include "tess/base/atomic_file.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

namespace tess::base {
namespace {

namespace fs = std::filesystem;

class AtomicFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("tess_atomic_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  std::vector<std::string> listing() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_))
      names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
  }
  static std::string read(const std::string& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  }

  fs::path dir_;
};

TEST_F(AtomicFile, TheTemporaryIsNamedForThePathAndTheProcess) {
  EXPECT_EQ(temp_path_for("a/b.hdf5", 42), "a/b.hdf5.tmp-42");
  EXPECT_EQ(temp_path_for("v.mp4", 7, ".mp4"), "v.mp4.tmp-7.mp4");
  TempFile t(path("x.mp4"), ".mp4");
  EXPECT_EQ(t.temp(), temp_path_for(path("x.mp4"), ::getpid(), ".mp4"));
}

TEST_F(AtomicFile, WritesTheWholeFileAndLeavesOnlyIt) {
  write_file_atomic(path("a.txt"), "first\n");
  write_file_atomic(path("a.txt"), [](std::ostream& out) { out << "second " << 2 << "\n"; });
  EXPECT_EQ(read(path("a.txt")), "second 2\n");
  EXPECT_EQ(listing(), std::vector<std::string>{"a.txt"});
}

TEST_F(AtomicFile, AFailedCreateSaysSoAndLeavesNothing) {
  try {
    write_file_atomic(path("missing/a.txt"), "x");
    FAIL() << "no error";
  } catch (const AtomicWriteError& e) {
    EXPECT_EQ(e.step, AtomicWriteError::Step::create);
    EXPECT_EQ(e.temp, temp_path_for(path("missing/a.txt"), ::getpid()));
    EXPECT_EQ(e.reason, "No such file or directory");
  }
  EXPECT_TRUE(listing().empty());
}

TEST_F(AtomicFile, AFailedWriteLeavesNoTemporaryAndTheOldFile) {
  write_file_atomic(path("a.txt"), "old");
  try {
    write_file_atomic(path("a.txt"), [](std::ostream& out) {
      out << "half";
      out.setstate(std::ios::badbit);  // as a full disk would
    });
    FAIL() << "no error";
  } catch (const AtomicWriteError& e) {
    EXPECT_EQ(e.step, AtomicWriteError::Step::write);
    EXPECT_EQ(e.reason, "write failed");
  }
  EXPECT_EQ(listing(), std::vector<std::string>{"a.txt"});
  EXPECT_EQ(read(path("a.txt")), "old");
}

TEST_F(AtomicFile, AThrowingWriterLeavesNoTemporary) {
  EXPECT_THROW(write_file_atomic(path("a.txt"),
                                 [](std::ostream& out) {
                                   out << "half";
                                   throw std::runtime_error("stop");
                                 }),
               std::runtime_error);
  EXPECT_TRUE(listing().empty());
}

TEST_F(AtomicFile, AFailedRenameLeavesNoTemporary) {
  fs::create_directories(path("d/inside"));  // a non-empty folder cannot be replaced by a file
  try {
    write_file_atomic(path("d"), "x");
    FAIL() << "no error";
  } catch (const AtomicWriteError& e) {
    EXPECT_EQ(e.step, AtomicWriteError::Step::rename);
    EXPECT_FALSE(e.reason.empty());
  }
  EXPECT_EQ(listing(), std::vector<std::string>{"d"});
}

TEST_F(AtomicFile, ATempFileIsRemovedUnlessCommitted) {
  {
    TempFile t(path("h.hdf5"));
    std::ofstream(t.temp()) << "abandoned";
  }
  EXPECT_TRUE(listing().empty());
  {
    TempFile t(path("h.hdf5"));
    std::ofstream(t.temp()) << "kept";
    EXPECT_FALSE(t.commit());
  }
  EXPECT_EQ(listing(), std::vector<std::string>{"h.hdf5"});
  EXPECT_EQ(read(path("h.hdf5")), "kept");
  fs::create_directories(path("d/inside"));
  TempFile t(path("d"));
  std::ofstream(t.temp()) << "x";
  EXPECT_TRUE(t.commit());
  EXPECT_EQ(listing(), (std::vector<std::string>{"d", "h.hdf5"}));
}

}  // namespace
}  // namespace tess::base
