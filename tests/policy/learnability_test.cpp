// What makes planned demos learnable: relative token positions (tokens move with the eef, a
// layout shifted with the hand gives identical inputs, the flag survives checkpoints and version
// 1 files load with it off), repeated start windows, and the identity embeddings' initial scale.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "synthetic.hpp"
#include "tess/nn/batch.hpp"
#include "tess/nn/checkpoint.hpp"
#include "tess/nn/relative.hpp"
#include "tess/nn/reliance.hpp"
#include "tess/nn/train.hpp"
#include "test_util.hpp"

namespace tess::nn {
namespace {

PolicyConfig relative_config() {
  PolicyConfig c = test::small_config(3, 7, {2});
  c.relative_positions = true;
  return c;
}

TEST(Relative, SubtractsTheEefFromEveryTokenPositionOnly) {
  const PolicyConfig c = relative_config();
  Eigen::MatrixXf obs = Eigen::MatrixXf::Random(21, 2), proprio = Eigen::MatrixXf::Random(9, 2);
  const Eigen::MatrixXf before = obs;
  make_relative(c, obs, proprio);
  for (int b = 0; b < 2; ++b)
    for (int t = 0; t < 3; ++t)
      for (int k = 0; k < 7; ++k)
        EXPECT_FLOAT_EQ(obs(t * 7 + k, b), before(t * 7 + k, b) - (k < 3 ? proprio(k, b) : 0.0f))
            << b << " " << t << " " << k;
  PolicyConfig off = c;
  off.relative_positions = false;
  Eigen::MatrixXf same = before;
  make_relative(off, same, proprio);
  EXPECT_EQ(same, before);
  Eigen::MatrixXf wrong = Eigen::MatrixXf::Zero(14, 2);
  test::expect_error<std::invalid_argument>([&] { make_relative(c, wrong, proprio); },
                                            "relative positions: obs is 14x2");
}

TEST(Relative, ConfigNeedsThreePositionFeatures) {
  PolicyConfig c = test::small_config(3, 2, {2});
  c.relative_positions = true;
  test::expect_error<std::invalid_argument>([&] { c.validate(); },
                                            "relative_positions needs obs_dim");
}

TEST(Relative, ShiftingLayoutAndHandTogetherLeavesTheInputsUnchanged) {
  const PolicyConfig c = relative_config();
  const Dataset data = test::smooth_demos(c, 3, 10, 4);
  Dataset moved = data;
  for (Demo& d : moved.demos) {
    for (int t = 0; t < 3; ++t) d.obs.middleRows(t * 7, 3).array() += 0.25f;
    d.proprio.topRows(3).array() += 0.25f;
  }
  const Normalization n = compute_normalization(data, c), m = compute_normalization(moved, c);
  EXPECT_TRUE(n.obs.mean.isApprox(m.obs.mean, 1e-5f))
      << n.obs.mean.transpose() << " vs " << m.obs.mean.transpose();
  EXPECT_TRUE(n.obs.scale.isApprox(m.obs.scale, 1e-4f));
  Condition<float> a, b;
  make_condition(c, n, data.demos[0].obs, data.demos[0].proprio, std::vector<int>(10, 0), a);
  make_condition(c, n, moved.demos[0].obs, moved.demos[0].proprio, std::vector<int>(10, 0), b);
  EXPECT_TRUE(a.obs.isApprox(b.obs, 1e-4f));
  // Without the flag the shift shows in the obs tokens.
  PolicyConfig off = c;
  off.relative_positions = false;
  make_condition(off, n, data.demos[0].obs, data.demos[0].proprio, std::vector<int>(10, 0), a);
  make_condition(off, n, moved.demos[0].obs, moved.demos[0].proprio, std::vector<int>(10, 0), b);
  EXPECT_FALSE(a.obs.isApprox(b.obs, 1e-4f));
}

TEST(Relative, FlagSurvivesCheckpointsAndVersionOneLoadsWithItOff) {
  const PolicyConfig c = relative_config();
  const Dataset data = test::smooth_demos(c, 2, 8, 5);
  TrainOptions o;
  o.steps = 3;
  o.batch = 4;
  const Policy p = train_policy(data, c, o);
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("tess_rel_" + std::to_string(::getpid()) + ".ckpt"))
                               .string();
  save_policy(p, path);
  EXPECT_TRUE(load_policy(path, c).config.relative_positions);
  // A version 1 file: the same payload without the flag byte (after the levels) and without
  // version 3's pose-encoder flag (0) and version 4's empty description (its length, 8 zero
  // bytes) at the end, checksum redone.
  std::ifstream in(path, std::ios::binary);
  std::string file((std::istreambuf_iterator<char>(in)), {});
  in.close();
  const size_t header = 8 + 4 + 8, flag = header + 10 * 4 + 4 + 4 * c.levels.size();
  ASSERT_EQ(file[flag], 1);
  std::string payload = file.substr(header, file.size() - header - 8);
  payload.erase(flag - header, 1);
  ASSERT_EQ(payload.substr(payload.size() - 9), std::string(9, '\0'));
  payload.resize(payload.size() - 9);
  uint64_t h = 1469598103934665603ull;
  for (char ch : payload) h = (h ^ static_cast<unsigned char>(ch)) * 1099511628211ull;
  const uint32_t version = 1;
  const uint64_t size = payload.size();
  std::string old = file.substr(0, 8);
  old.append(reinterpret_cast<const char*>(&version), 4)
      .append(reinterpret_cast<const char*>(&size), 8);
  old += payload;
  old.append(reinterpret_cast<const char*>(&h), 8);
  std::ofstream(path, std::ios::binary | std::ios::trunc) << old;
  const Policy q = load_policy(path);
  EXPECT_FALSE(q.config.relative_positions);
  EXPECT_EQ(q.model->params().value, p.model->params().value);
  std::filesystem::remove(path);
}

TEST(StartWindows, RepeatedStartWindowsChangeTrainingAndBadValuesAreNamed) {
  const PolicyConfig c = test::small_config(2, 4, {2});
  const Dataset data = test::smooth_demos(c, 3, 12, 6);
  TrainOptions o;
  o.steps = 4;
  o.batch = 4;
  const Policy plain = train_policy(data, c, o);
  o.start_steps = 3;
  o.start_repeat = 4;
  const Policy weighted = train_policy(data, c, o);
  EXPECT_NE(plain.losses, weighted.losses);
  o.start_repeat = 0;
  test::expect_error<std::invalid_argument>([&] { train_policy(data, c, o); }, "start_repeat");
}

// starts_first trains on the stage-start windows alone at first: where only the instruction
// decides. A policy trained on nothing else fits those windows better than one that saw them
// among all the others for the same steps.
TEST(StartWindows, StartsFirstTrainsOnTheStageStartWindowsAlone) {
  const PolicyConfig c = test::small_config(2, 4, {2});
  const Dataset data = test::smooth_demos(c, 4, 40, 6);
  TrainOptions o = test::tiny_schedule(300);
  o.start_steps = 2;
  o.start_repeat = 1;
  const Policy plain = train_policy(data, c, o);
  o.starts_first = o.steps;
  const Policy first = train_policy(data, c, o);
  EXPECT_NE(plain.losses, first.losses);
  const double plain_loss = instruction_reliance(plain, data, 2).at(0).loss;
  const double first_loss = instruction_reliance(first, data, 2).at(0).loss;
  EXPECT_LT(first_loss, 0.5 * plain_loss) << plain_loss;
  o.start_steps = 0;
  test::expect_error<std::invalid_argument>([&] { train_policy(data, c, o); }, "starts_first");
}

TEST(IdentityInit, ScalesTheEntityAndInstructionEmbeddingsOnly) {
  const PolicyConfig c = test::small_config(4, 4, {3, 3});
  const Dataset data = test::smooth_demos(c, 2, 8, 7);
  TrainOptions o;
  o.steps = 0;
  const Policy small = train_policy(data, c, o);
  o.identity_init = 1.0;
  const Policy big = train_policy(data, c, o);
  auto rms = [](const Policy& p, const std::string& name) {
    const Params<float>& ps = p.model->params();
    for (const ParamEntry& e : ps.entries())
      if (e.name == name)
        return std::sqrt(
            ps.value
                .segment(static_cast<Eigen::Index>(e.offset), static_cast<Eigen::Index>(e.size()))
                .squaredNorm() /
            e.size());
    ADD_FAILURE() << "no parameter " << name;
    return 0.0f;
  };
  for (const char* name : {"obs.pos", "instr.level", "instr.slot"}) {
    EXPECT_LT(rms(small, name), 0.05f) << name;
    EXPECT_GT(rms(big, name), 0.5f) << name;
  }
  EXPECT_FLOAT_EQ(rms(small, "head.pos"), rms(big, "head.pos"));
  o.identity_init = 0;
  test::expect_error<std::invalid_argument>([&] { train_policy(data, c, o); }, "identity_init");
}

}  // namespace
}  // namespace tess::nn
