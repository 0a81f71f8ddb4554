// Checkpoints: exact round trip, training continues identically after a reload, training stopped
// part way resumes from its training checkpoint to the same bits, and every kind of damaged or
// mismatched file is rejected with an error naming it.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "synthetic.hpp"
#include "tess/nn/checkpoint.hpp"
#include "tess/nn/observation.hpp"
#include "tess/nn/sampler.hpp"
#include "tess/nn/train.hpp"
#include "test_util.hpp"

namespace tess::nn {
namespace {

namespace fs = std::filesystem;

class Checkpoint : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("tess_ckpt_" + std::to_string(::getpid()) + "_" +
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
void write_all(const std::string& p, const std::string& s) {
  std::ofstream(p, std::ios::binary) << s;
}

// Weights, optimizer state, EMA and loss curve equal, bit for bit.
void expect_same_training(const Policy& a, const Policy& b) {
  EXPECT_EQ(a.model->params().value, b.model->params().value);
  EXPECT_EQ(a.optimizer.m, b.optimizer.m);
  EXPECT_EQ(a.optimizer.v, b.optimizer.v);
  EXPECT_EQ(a.optimizer.step, b.optimizer.step);
  EXPECT_EQ(a.ema, b.ema);
  EXPECT_EQ(a.losses, b.losses);
}

TEST_F(Checkpoint, RoundTripIsExact) {
  const PolicyConfig c = test::small_config(2, 4, {2, 3});
  const Dataset data = test::smooth_demos(c, 3, 8, 1);
  Policy p = trained(c, data);
  EncoderConfig enc;
  enc.seed = 77;
  p.encoder = enc;
  p.description = "{\"obs\": \"rgb\"}";
  save_policy(p, path("a.ckpt"));
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator{}), 1)
      << "temporary file left behind";
  Policy q = load_policy(path("a.ckpt"), c);
  EXPECT_EQ(q.config, p.config);
  expect_same_training(q, p);
  ASSERT_TRUE(q.encoder.has_value());
  EXPECT_EQ(*q.encoder, enc);
  EXPECT_EQ(q.description, p.description);
  const std::string other = "{}";
  save_policy(p, path("b.ckpt"), &other);
  EXPECT_EQ(load_policy(path("b.ckpt")).description, "{}");
  fs::remove(path("b.ckpt"));
  EXPECT_EQ(q.norm.obs.scale, p.norm.obs.scale);
  EXPECT_EQ(q.norm.action.mean, p.norm.action.mean);
  Rng r1(4), r2(4);
  const Demo& d = data.demos[0];
  EXPECT_EQ(sample_chunk(p, d.obs.col(0), d.proprio.col(0), d.instruction, r1),
            sample_chunk(q, d.obs.col(0), d.proprio.col(0), d.instruction, r2));
}

// The pretrained pose encoder travels in the policy's checkpoint and in its own cache file.
TEST_F(Checkpoint, PoseEncoderRoundTripsInThePolicyAndAlone) {
  const PolicyConfig c = test::small_config(2, 4, {2});
  const Dataset data = test::smooth_demos(c, 2, 6, 3);
  Policy p = trained(c, data);
  PoseEncoderConfig ec;
  ec.height = ec.width = 8, ec.channels = 2, ec.features = 2, ec.hidden = 4, ec.targets = 8,
  ec.seed = 5;
  auto enc = std::make_shared<PoseEncoder>(ec);
  enc->targets.mean.setConstant(0.25f);
  enc->targets.scale.setConstant(2.0f);
  p.pose_encoder = enc;
  save_policy(p, path("a.ckpt"));
  const Policy q = load_policy(path("a.ckpt"), c);
  ASSERT_TRUE(q.pose_encoder);
  EXPECT_EQ(q.pose_encoder->config(), ec);
  EXPECT_EQ(q.pose_encoder->params().value, enc->params().value);
  EXPECT_EQ(q.pose_encoder->targets.mean, enc->targets.mean);
  const std::vector<uint8_t> frame(8 * 8 * 3, 90);
  EXPECT_EQ(q.pose_encoder->encode({frame.data(), frame.data()}, 1),
            enc->encode({frame.data(), frame.data()}, 1));

  save_pose_encoder(*enc, path("e.tenc"));
  EXPECT_EQ(load_pose_encoder(path("e.tenc")).params().value, enc->params().value);
  std::string bad = read_all(path("e.tenc"));
  bad[bad.size() / 2] ^= 0x10;
  write_all(path("bad.tenc"), bad);
  test::expect_error<CheckpointError>([&] { load_pose_encoder(path("bad.tenc")); },
                                      "checkpoint '" + path("bad.tenc") + "': checksum mismatch");
  test::expect_error<CheckpointError>([&] { load_pose_encoder(path("a.ckpt")); },
                                      "not a tessera pose encoder (bad magic)");

  // An encoder whose estimates do not fit the policy's tokens is named.
  ec.targets = 6;
  p.pose_encoder = std::make_shared<PoseEncoder>(ec);
  save_policy(p, path("mismatch.ckpt"));
  expect_rejected(path("mismatch.ckpt"),
                  "the pose encoder estimates 6 numbers, the policy reads 8");

  // A policy of 11-number tokens reads 7 estimates a token, and the keypoints after them.
  const PolicyConfig k = test::small_config(2, kPoseDim + kKeypointDim, {2});
  Policy pk = trained(k, test::smooth_demos(k, 2, 6, 3));
  ec.targets = 2 * kPoseDim;
  pk.pose_encoder = std::make_shared<PoseEncoder>(ec);
  save_policy(pk, path("keypoints.ckpt"));
  EXPECT_EQ(load_policy(path("keypoints.ckpt"), k).pose_encoder->config(), ec);
  ec.targets = 2 * (kPoseDim + kKeypointDim);
  pk.pose_encoder = std::make_shared<PoseEncoder>(ec);
  save_policy(pk, path("keypoints_mismatch.ckpt"));
  expect_rejected(path("keypoints_mismatch.ckpt"),
                  "the pose encoder estimates 22 numbers, the policy reads 14");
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
  expect_rejected(path("version.ckpt"), "version 7, this build reads versions 1 to 5");

  expect_rejected(path("missing.ckpt"), "cannot open");
}

TEST_F(Checkpoint, MismatchedConfigIsRejected) {
  const PolicyConfig c = test::small_config(2, 4, {2});
  const Dataset data = test::smooth_demos(c, 2, 6, 3);
  save_policy(trained(c, data), path("a.ckpt"));
  PolicyConfig other = c;
  other.levels = {3};
  test::expect_error<CheckpointError>([&] { load_policy(path("a.ckpt"), other); },
                                      "made for a different network");
}

// Options for the resume tests: EMA, two threads, repeated windows and checkpoints mid-epoch.
TrainOptions resumable(const std::string& checkpoint) {
  TrainOptions o;
  o.steps = 37;
  o.batch = 8;
  o.ema = 0.9;
  o.threads = 2;
  o.seed = 21;
  o.start_steps = 2;
  o.start_repeat = 3;
  o.time = TimeSampling::Beta;
  o.checkpoint_path = checkpoint;
  o.checkpoint_every = 10;
  o.progress_every = 5;
  return o;
}

struct Stopped : std::runtime_error {
  Stopped() : std::runtime_error("stopped") {}
};

// Trains with `options` whole, and again stopped after `stop_at` steps (its last checkpoint,
// at `checkpoint`, written at step `checkpointed`) and resumed from it: every bit must match.
// Returns the whole run.
Policy expect_resumes_to_the_same_bits(const Dataset& data, const PolicyConfig& c,
                                       const TrainOptions& options, int stop_at,
                                       const std::string& checkpoint, int checkpointed) {
  Policy whole = train_policy(data, c, options);
  TrainOptions o = options;
  o.checkpoint_path = checkpoint;
  o.progress = [stop_at](const TrainProgress& p) {
    if (p.step == stop_at) throw Stopped();
  };
  EXPECT_THROW(train_policy(data, c, o), Stopped);
  EXPECT_EQ(load_training(checkpoint).state.step, checkpointed);
  o.progress = nullptr;
  expect_same_training(train_policy(data, c, o), whole);
  return whole;
}

// obs_noise's draws come from the step alone, and starts_first's from the data stream the
// checkpoint keeps: a run stopped part way resumes to the same bits with either. The run with
// starts_first stops after its checkpoint at step 10, within its 15 steps.
TEST_F(Checkpoint, TrainingWithObsNoiseOrStartsFirstResumesToTheSameBits) {
  const PolicyConfig c = test::small_config(2, 4, {2, 3});
  const Dataset data = test::smooth_demos(c, 3, 10, 5);
  const Policy plain = train_policy(data, c, resumable(""));
  TrainOptions noisy = resumable("");
  noisy.obs_noise = 0.2;
  EXPECT_NE(expect_resumes_to_the_same_bits(data, c, noisy, 25, path("n.tpol.partial"), 20).losses,
            plain.losses);
  TrainOptions starts = resumable("");
  starts.starts_first = 15;
  EXPECT_NE(expect_resumes_to_the_same_bits(data, c, starts, 15, path("s.tpol.partial"), 10).losses,
            plain.losses);
}

TEST_F(Checkpoint, TrainingStoppedPartWayResumesToTheSameBits) {
  const PolicyConfig c = test::small_config(2, 4, {2, 3});
  const Dataset data = test::smooth_demos(c, 3, 10, 5);
  const Policy whole = train_policy(data, c, resumable(""));

  // Stop at step 25 (a checkpoint was written at 20), as a kill would.
  const std::string partial = path("p.tpol.partial");
  TrainOptions o = resumable(partial);
  o.progress = [](const TrainProgress& p) {
    if (p.step == 25) throw Stopped();
  };
  EXPECT_THROW(train_policy(data, c, o), Stopped);
  ASSERT_TRUE(fs::exists(partial));
  EXPECT_EQ(load_training(partial).state.step, 20);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator{}), 1)
      << "temporary file left behind";

  // Resume: steps 20..36 again, and every bit equals the uninterrupted run's.
  int resumed_at = -1;
  o.progress = nullptr;
  o.resumed = [&](int step) { resumed_at = step; };
  const Policy again = train_policy(data, c, o);
  EXPECT_EQ(resumed_at, 20);
  expect_same_training(again, whole);
  save_policy(whole, path("whole.tpol"));
  save_policy(again, path("again.tpol"));
  EXPECT_TRUE(read_all(path("whole.tpol")) == read_all(path("again.tpol")))
      << "the saved policies differ";

  // Finetuning resumes the same way, from a checkpoint holding the base policy's losses too.
  Policy base_a = train_policy(data, c, resumable("")),
         base_b = train_policy(data, c, resumable(""));
  TrainOptions f = resumable("");
  f.steps = 23;
  finetune(base_a, data, f);
  f.checkpoint_path = path("f.tpol.partial");
  f.progress = [](const TrainProgress& p) {
    if (p.step == 15) throw Stopped();
  };
  EXPECT_THROW(finetune(base_b, data, f), Stopped);
  Policy base_c = train_policy(data, c, resumable(""));
  f.progress = nullptr;
  finetune(base_c, data, f);
  EXPECT_EQ(base_c.losses, base_a.losses);
  EXPECT_EQ(base_c.model->params().value, base_a.model->params().value);
  EXPECT_EQ(base_c.ema, base_a.ema);
}

TEST_F(Checkpoint, DamagedOrForeignTrainingCheckpointsAreNamed) {
  const PolicyConfig c = test::small_config(2, 4, {2});
  const Dataset data = test::smooth_demos(c, 2, 8, 6);
  const std::string partial = path("p.tpol.partial");
  TrainOptions o = resumable(partial);
  o.progress = [](const TrainProgress& p) {
    if (p.step == 15) throw Stopped();
  };
  EXPECT_THROW(train_policy(data, c, o), Stopped);
  o.progress = nullptr;
  const std::string good = read_all(partial);

  write_all(partial, good.substr(0, good.size() - 5));
  test::expect_error<CheckpointError>([&] { train_policy(data, c, o); },
                                      "checkpoint '" + partial + "': payload size");
  std::string bad = good;
  bad[bad.size() / 3] ^= 0x10;
  write_all(partial, bad);
  test::expect_error<CheckpointError>([&] { train_policy(data, c, o); }, "checksum mismatch");
  write_all(partial, good);
  test::expect_error<CheckpointError>([&] { load_policy(partial); },
                                      "not a tessera policy checkpoint");

  // Another schedule or seed cannot continue from it.
  TrainOptions other = o;
  other.steps = 40;
  test::expect_error<CheckpointError>([&] { train_policy(data, c, other); },
                                      "made by other training (37 steps, not 40)");
  other = o;
  other.seed = 5;
  test::expect_error<CheckpointError>([&] { train_policy(data, c, other); },
                                      "made by other training (seed 21, not 5)");
}

}  // namespace
}  // namespace tess::nn
