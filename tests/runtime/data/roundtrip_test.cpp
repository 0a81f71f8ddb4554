// Writing and reading back: bit-for-bit equality, masks, per-tuple counts, summary, merge.
#include <algorithm>
#include <set>

#include "temp_dir.hpp"

using namespace tess::data;
using namespace tess::data::testing;

namespace {

void expect_same(const DemoRecord& a, const DemoRecord& b) {
  EXPECT_EQ(a.task, b.task);
  EXPECT_EQ(a.factors, b.factors);
  EXPECT_EQ(a.tuple, b.tuple);
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.attempts, b.attempts);
  EXPECT_EQ(a.steps, b.steps);
  EXPECT_EQ(a.image_height, b.image_height);
  EXPECT_EQ(a.image_width, b.image_width);
  // operator== on float / double vectors compares values; memcmp-equal sizes make it bitwise
  // for the finite numbers the writer accepts.
  EXPECT_TRUE(a.actions == b.actions);
  EXPECT_TRUE(a.rewards == b.rewards);
  EXPECT_TRUE(a.dones == b.dones);
  EXPECT_TRUE(a.states == b.states);
  EXPECT_TRUE(a.agentview_image == b.agentview_image);
  EXPECT_TRUE(a.robot0_eye_in_hand_image == b.robot0_eye_in_hand_image);
  EXPECT_TRUE(a.robot0_eef_pos == b.robot0_eef_pos);
  EXPECT_TRUE(a.robot0_eef_quat == b.robot0_eef_quat);
  EXPECT_TRUE(a.robot0_gripper_qpos == b.robot0_gripper_qpos);
  EXPECT_TRUE(a.object == b.object);
}

}  // namespace

TEST_F(DataTest, RoundTripIsExact) {
  const std::string path = file("d.hdf5");
  DatasetInfo info = synthetic_info();
  info.attempts = 20;
  info.attributes["camera"] = "agentview 84";
  std::vector<DemoRecord> demos;
  for (int i = 0; i < 7; ++i) demos.push_back(synthetic_demo(i, synthetic_tuple(i), {30 + i}));
  {
    DatasetWriter w(path, info);
    for (const auto& d : demos) w.add(d);
    w.finish();
  }
  Dataset ds = Dataset::open(path);
  EXPECT_EQ(ds.path(), path);
  ASSERT_EQ(ds.size(), 7);
  long steps = 0;
  for (const auto& d : demos) steps += d.steps;
  EXPECT_EQ(ds.total_steps(), steps);
  EXPECT_EQ(ds.info().env_args, info.env_args);
  EXPECT_EQ(ds.info().key, info.key);
  EXPECT_EQ(ds.info().attempts, 20);
  EXPECT_EQ(ds.info().attributes, info.attributes);
  EXPECT_EQ(ds.factors(), demos[0].factors);
  EXPECT_DOUBLE_EQ(ds.planner_success_rate(), 7.0 / 20.0);
  for (int i = 0; i < 7; ++i) expect_same(ds.read(i), demos[i]);
}

TEST_F(DataTest, ReadWithoutImagesKeepsTheirSize) {
  const std::string path = file("d.hdf5");
  write(path, 2);
  DemoRecord r = Dataset::open(path).read(1, false);
  EXPECT_TRUE(r.agentview_image.empty());
  EXPECT_TRUE(r.robot0_eye_in_hand_image.empty());
  EXPECT_EQ(r.image_height, 84);
  EXPECT_EQ(r.image_width, 84);
  EXPECT_EQ(r.actions, synthetic_demo(1, synthetic_tuple(1)).actions);
}

TEST_F(DataTest, DemosWithoutCamerasHaveNoImageKeys) {
  const std::string path = file("d.hdf5");
  SyntheticShape shape;
  shape.height = shape.width = 0;
  write(path, 3, shape);
  Dataset ds = Dataset::open(path);
  expect_same(ds.read(2), synthetic_demo(2, synthetic_tuple(2), shape));
  EXPECT_NE(ds.summary().find("no cameras"), std::string::npos);
}

TEST_F(DataTest, AttemptsDefaultToTheDemosOwn) {
  const std::string path = file("d.hdf5");
  write(path, 6);
  Dataset ds = Dataset::open(path);
  int attempts = 0;
  for (int i = 0; i < 6; ++i) attempts += synthetic_demo(i, synthetic_tuple(i)).attempts;
  EXPECT_EQ(ds.info().attempts, attempts);
  EXPECT_GT(attempts, 6);  // the synthetic demos include retried ones
}

TEST_F(DataTest, MasksPartitionTheDemos) {
  const std::string path = file("d.hdf5");
  WriteOptions o;
  o.valid_fraction = 0.25;
  o.mask_seed = 3;
  write(path, 21, {8, 16, 16}, 0, o);
  Dataset ds = Dataset::open(path);
  std::vector<int> train = ds.mask("train"), valid = ds.mask("valid");
  EXPECT_EQ(valid.size(), 5u);  // floor(0.25 * 21), as robomimic's split_train_val
  std::vector<int> all = train;
  all.insert(all.end(), valid.begin(), valid.end());
  std::sort(all.begin(), all.end());
  std::vector<int> expected(21);
  for (int i = 0; i < 21; ++i) expected[i] = i;
  EXPECT_EQ(all, expected);
  EXPECT_TRUE(std::is_sorted(valid.begin(), valid.end()));
  // Seeded: the same seed gives the same split, another seed another.
  write(file("same.hdf5"), 21, {8, 16, 16}, 0, o);
  EXPECT_EQ(Dataset::open(file("same.hdf5")).mask("valid"), valid);
  o.mask_seed = 4;
  write(file("other.hdf5"), 21, {8, 16, 16}, 0, o);
  EXPECT_NE(Dataset::open(file("other.hdf5")).mask("valid"), valid);
  EXPECT_NE(error_of([&] { ds.mask("test"); }).find("d.hdf5: mask/test: missing"),
            std::string::npos);
}

TEST_F(DataTest, PerTupleAndSummary) {
  const std::string path = file("d.hdf5");
  DatasetInfo info = synthetic_info();
  info.attempts = 12;
  {
    DatasetWriter w(path, info);
    for (int i = 0; i < 8; ++i) w.add(synthetic_demo(i, synthetic_tuple(i % 2), {10 + i, 8, 8}));
    w.finish();
  }
  Dataset ds = Dataset::open(path);
  std::vector<TupleCount> counts = ds.per_tuple();
  ASSERT_EQ(counts.size(), 2u);
  EXPECT_EQ(counts[0].tuple, synthetic_tuple(0));
  EXPECT_EQ(counts[0].demos, 4);
  EXPECT_EQ(counts[0].steps, 10 + 12 + 14 + 16);
  EXPECT_EQ(counts[1].steps, 11 + 13 + 15 + 17);
  EXPECT_EQ(ds.summary(), path +
                              ": 8 demos, 108 steps (13.5 per demo), 2 cameras 8x8\n"
                              "task pick_place_press; masks: 8 train, 0 valid\n"
                              "planner success rate 66.7% (8 demos from 12 episodes)\n"
                              "demos per tuple (obj, cont, button):\n"
                              "  (red_cube, bowl, right): 4 demos, 52 steps\n"
                              "  (blue_cube, bowl, left): 4 demos, 56 steps");
}

TEST_F(DataTest, EmptyDatasetOpens) {
  const std::string path = file("d.hdf5");
  write(path, 0);
  Dataset ds = Dataset::open(path);
  EXPECT_EQ(ds.size(), 0);
  EXPECT_EQ(ds.total_steps(), 0);
  EXPECT_TRUE(ds.mask("train").empty());
}

TEST_F(DataTest, MergeOfShardsEqualsOneWriter) {
  WriteOptions o;
  o.valid_fraction = 0.2;
  o.mask_seed = 9;
  write(file("whole.hdf5"), 10, {12, 16, 16}, 0, o);
  write(file("s0.hdf5"), 4, {12, 16, 16}, 0);
  write(file("s1.hdf5"), 1, {12, 16, 16}, 4);
  write(file("s2.hdf5"), 5, {12, 16, 16}, 5);
  merge({file("s0.hdf5"), file("s1.hdf5"), file("s2.hdf5")}, file("merged.hdf5"), synthetic_info(),
        o);
  Dataset whole = Dataset::open(file("whole.hdf5"));
  Dataset merged = Dataset::open(file("merged.hdf5"));
  ASSERT_EQ(merged.size(), 10);
  EXPECT_EQ(merged.total_steps(), whole.total_steps());
  EXPECT_EQ(merged.info().attempts, whole.info().attempts);
  EXPECT_EQ(merged.info().env_args, whole.info().env_args);
  EXPECT_EQ(merged.mask("valid"), whole.mask("valid"));
  EXPECT_EQ(merged.mask("train"), whole.mask("train"));
  for (int i = 0; i < 10; ++i) expect_same(merged.read(i), whole.read(i));
  EXPECT_EQ(merged.summary().substr(merged.path().size()),
            whole.summary().substr(whole.path().size()));
}

TEST_F(DataTest, MergeRejectsMismatchedShards) {
  write(file("a.hdf5"), 2, {5, 16, 16});
  write(file("b.hdf5"), 2, {5, 8, 8});
  std::string msg = error_of([&] {
    merge({file("a.hdf5"), file("b.hdf5")}, file("m.hdf5"), synthetic_info());
  });
  EXPECT_NE(msg.find(file("b.hdf5") + ": data: demo dimensions"), std::string::npos) << msg;
  EXPECT_FALSE(std::filesystem::exists(file("m.hdf5")));
  EXPECT_EQ(listing().size(), 2u);  // no temporary left
  msg = error_of([&] {
    merge({file("a.hdf5"), file("missing.hdf5")}, file("m.hdf5"), synthetic_info());
  });
  EXPECT_EQ(msg, file("missing.hdf5") + ": no such file");
}
