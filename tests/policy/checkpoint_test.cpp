// Checkpoints: exact round trip, training continues identically after a reload, and every kind of
// damaged or mismatched file is rejected with an error naming it.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "synthetic.hpp"
#include "test_util.hpp"
#include "tess/nn/checkpoint.hpp"
#include "tess/nn/sampler.hpp"
#include "tess/nn/train.hpp"

namespace tess::nn {
namespace {

namespace fs = std::filesystem;

class Checkpoint : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("tess_ckpt_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  static Policy trained(const PolicyConfig& c, const Dataset& data) {
    TrainOptions o;
    o.steps = 5;
    o.batch = 4;
    o.ema = 0.5;
    return train_policy(data, c, o);
  }

  // Expects load_policy to throw CheckpointError whose message contains both the path and `what`.
  static void expect_rejected(const std::string& file, const std::string& what) {
    test::expect_error<CheckpointError>([&] { load_policy(file); }, "checkpoint '" + file + "': ");
    test::expect_error<CheckpointError>([&] { load_policy(file); }, what);
  }

  fs::path dir_;
};

std::string read_all(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}
void write_all(const std::string& p, const std::string& s) { std::ofstream(p, std::ios::binary) << s; }

TEST_F(Checkpoint, RoundTripIsExact) {
  const PolicyConfig c = test::small_config(2, 4, {2, 3});
  const Dataset data = test::smooth_demos(c, 3, 8, 1);
  Policy p = trained(c, data);
  EncoderConfig enc;
  enc.seed = 77;
  p.encoder = enc;
  save_policy(p, path("a.ckpt"));
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator{}), 1) << "temporary file left behind";
  Policy q = load_policy(path("a.ckpt"), c);
  EXPECT_EQ(q.config, p.config);
  EXPECT_EQ(q.model->params().value, p.model->params().value);
  EXPECT_EQ(q.optimizer.m, p.optimizer.m);
  EXPECT_EQ(q.optimizer.v, p.optimizer.v);
  EXPECT_EQ(q.optimizer.step, p.optimizer.step);
  EXPECT_EQ(q.ema, p.ema);
  EXPECT_EQ(q.losses, p.losses);
  ASSERT_TRUE(q.encoder.has_value());
  EXPECT_EQ(*q.encoder, enc);
  EXPECT_EQ(q.norm.obs.scale, p.norm.obs.scale);
  EXPECT_EQ(q.norm.action.mean, p.norm.action.mean);
  Rng r1(4), r2(4);
  const Demo& d = data.demos[0];
  EXPECT_EQ(sample_chunk(p, d.obs.col(0), d.proprio.col(0), d.instruction, r1),
            sample_chunk(q, d.obs.col(0), d.proprio.col(0), d.instruction, r2));
}

TEST_F(Checkpoint, FinetuneAfterReloadMatchesUninterrupted) {
  const PolicyConfig c = test::small_config(2, 4, {2});
  const Dataset data = test::smooth_demos(c, 2, 8, 2);
  Policy a = trained(c, data);
  save_policy(a, path("a.ckpt"));
  Policy b = load_policy(path("a.ckpt"));
  TrainOptions o;
  o.steps = 4;
  o.batch = 4;
  o.seed = 9;
  finetune(a, data, o);
  finetune(b, data, o);
  EXPECT_EQ(a.model->params().value, b.model->params().value);
}

TEST_F(Checkpoint, DamagedFilesAreRejected) {
  const PolicyConfig c = test::small_config(2, 4, {2});
  const Dataset data = test::smooth_demos(c, 2, 6, 3);
  save_policy(trained(c, data), path("good.ckpt"));
  const std::string good = read_all(path("good.ckpt"));

  std::string bad = good;
  bad[bad.size() / 2] ^= 0x20;
  write_all(path("flipped.ckpt"), bad);
  expect_rejected(path("flipped.ckpt"), "checksum mismatch");

  write_all(path("short.ckpt"), good.substr(0, good.size() - 7));
  expect_rejected(path("short.ckpt"), "truncated or padded");

  bad = good;
  bad[0] = 'X';
  write_all(path("magic.ckpt"), bad);
  expect_rejected(path("magic.ckpt"), "bad magic");

  bad = good;
  bad[8] = 7;  // version field
  write_all(path("version.ckpt"), bad);
  expect_rejected(path("version.ckpt"), "version 7, this build reads versions 1 to 2");

  expect_rejected(path("missing.ckpt"), "cannot open");
}

TEST_F(Checkpoint, MismatchedConfigIsRejected) {
  const PolicyConfig c = test::small_config(2, 4, {2});
  const Dataset data = test::smooth_demos(c, 2, 6, 3);
  save_policy(trained(c, data), path("a.ckpt"));
  PolicyConfig other = c;
  other.levels = {3};
  test::expect_error<CheckpointError>([&] { load_policy(path("a.ckpt"), other); }, "made for a different network");
}

}  // namespace
}  // namespace tess::nn
