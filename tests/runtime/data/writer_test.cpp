// DatasetWriter: bad demos are refused with the key they would be stored under, and atomicity:
// nothing appears at the final path unless finish() completed.
#include <signal.h>
#include <sys/wait.h>

#include <cmath>
#include <limits>
#include <thread>

#include "temp_dir.hpp"

using namespace tess::data;
using namespace tess::data::testing;

TEST_F(DataTest, BadDemosAreRefusedAndTheWriterGoesOn) {
  const std::string path = file("d.hdf5");
  DatasetWriter w(path, synthetic_info());
  SyntheticShape small{10, 8, 8};
  DemoRecord d = synthetic_demo(0, synthetic_tuple(0), small);
  d.states[3 * 45 + 2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(error_of([&] { w.add(d); }), path + ": data/demo_0/states: value [3][2] is nan");
  d = synthetic_demo(0, synthetic_tuple(0), small);
  d.actions[5 * 7 + 6] = 1.5f;
  EXPECT_EQ(error_of([&] { w.add(d); }),
            path + ": data/demo_0/actions: value [5][6] = 1.5 is outside [-1, 1]");
  d = synthetic_demo(0, synthetic_tuple(0), small);
  d.robot0_eef_quat.pop_back();
  EXPECT_EQ(error_of([&] { w.add(d); }),
            path + ": data/demo_0/obs/robot0_eef_quat: expected 10 x 4 = 40 values, found 39");
  d = synthetic_demo(0, synthetic_tuple(0), small);
  d.tuple.pop_back();
  EXPECT_EQ(error_of([&] { w.add(d); }),
            path + ": data/demo_0: 3 factors but 2 levels in the tuple");

  w.add(synthetic_demo(0, synthetic_tuple(0), small));
  d = synthetic_demo(1, synthetic_tuple(1), {10, 16, 16});
  EXPECT_NE(error_of([&] { w.add(d); }).find(path + ": data/demo_1: dimensions"),
            std::string::npos);
  w.add(synthetic_demo(1, synthetic_tuple(1), small));
  w.finish();
  EXPECT_EQ(Dataset::open(path).size(), 2);
}

TEST_F(DataTest, BadOptionsAndReservedAttributes) {
  WriteOptions o;
  o.gzip_level = 10;
  EXPECT_EQ(error_of([&] { DatasetWriter(file("d.hdf5"), synthetic_info(), o); }),
            file("d.hdf5") + ": gzip_level must be 0..9, got 10");
  DatasetInfo info = synthetic_info();
  info.attributes["total"] = "3";
  EXPECT_EQ(error_of([&] { DatasetWriter(file("d.hdf5"), info); }),
            file("d.hdf5") + ": data: attribute name 'total' is reserved or empty");
  info = synthetic_info();
  info.attempts = 1;
  {
    DatasetWriter w(file("d.hdf5"), info);
    w.add(synthetic_demo(0, synthetic_tuple(0), {4, 8, 8}));
    w.add(synthetic_demo(1, synthetic_tuple(1), {4, 8, 8}));
    EXPECT_EQ(error_of([&] { w.finish(); }),
              file("d.hdf5") + ": data: attempts is 1 but the demos record 3 planner episodes");
    EXPECT_EQ(error_of([&] { w.finish(); }), file("d.hdf5") + ": finish() after a failed write");
  }
  EXPECT_TRUE(listing().empty());
}

TEST_F(DataTest, WriterDestroyedBeforeFinishLeavesNothing) {
  {
    DatasetWriter w(file("d.hdf5"), synthetic_info());
    w.add(synthetic_demo(0, synthetic_tuple(0), {6, 8, 8}));
    EXPECT_EQ(listing().size(), 1u);  // the temporary
  }
  EXPECT_TRUE(listing().empty());
}

TEST_F(DataTest, UnfinishedWriterKeepsTheOldFile) {
  const std::string path = file("d.hdf5");
  write(path, 2, {6, 8, 8});
  {
    DatasetWriter w(path, synthetic_info());
    w.add(synthetic_demo(5, synthetic_tuple(5), {6, 8, 8}));
  }
  EXPECT_EQ(Dataset::open(path).size(), 2);
  write(path, 3, {6, 8, 8});  // finish() replaces it
  EXPECT_EQ(Dataset::open(path).size(), 3);
  EXPECT_EQ(listing(), std::vector<std::string>{"d.hdf5"});
}

// A worker killed mid-write (or exiting without finishing) never leaves a file at the path.
TEST_F(DataTest, CrashMidWriteLeavesNoFileAtThePath) {
  const std::string path = file("d.hdf5");
  for (bool kill : {true, false}) {
    pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      DatasetWriter w(path, synthetic_info());
      for (int i = 0; i < 3; ++i) w.add(synthetic_demo(i, synthetic_tuple(i), {20, 16, 16}));
      if (kill) raise(SIGKILL);
      _exit(0);
    }
    int status = 0;
    ASSERT_EQ(waitpid(child, &status, 0), child);
    EXPECT_EQ(kill, WIFSIGNALED(status));
    EXPECT_FALSE(std::filesystem::exists(path));
    // The worker's temporary stays (no destructor runs after SIGKILL or _exit), under its own
    // name, until remove_stale_temporaries sees that its process is gone.
    const std::string temp = path + ".tmp-" + std::to_string(child);
    EXPECT_TRUE(std::filesystem::exists(temp));
    EXPECT_EQ(error_of([&] { Dataset::open(temp); }).rfind(temp + ": ", 0), 0u);
  }
  DatasetWriter live(path, synthetic_info());
  EXPECT_EQ(remove_stale_temporaries(path), 2);
  EXPECT_EQ(listing(), std::vector<std::string>{"d.hdf5.tmp-" + std::to_string(::getpid())});
}

// HDF5 here is not thread-safe; the library serialises its calls so threads may share it.
TEST_F(DataTest, ThreadsMayWriteAndReadAtOnce) {
  std::vector<std::thread> threads;
  std::vector<int> sizes(4, -1);
  for (int k = 0; k < 4; ++k)
    threads.emplace_back([&, k] {
      const std::string path = file("t" + std::to_string(k) + ".hdf5");
      write(path, 2 + k, {12, 16, 16}, 10 * k);
      Dataset ds = Dataset::open(path);
      bool same = true;
      for (int i = 0; i < ds.size(); ++i)
        same = same && ds.read(i).agentview_image ==
                           synthetic_demo(10 * k + i, synthetic_tuple(10 * k + i), {12, 16, 16})
                               .agentview_image;
      sizes[k] = same ? ds.size() : -2;
    });
  for (auto& t : threads) t.join();
  EXPECT_EQ(sizes, (std::vector<int>{2, 3, 4, 5}));
}
