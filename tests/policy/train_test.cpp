// Training: overfitting a tiny dataset, the sampler reproducing it, determinism, finetuning,
// freezing, the schedule, and bad data or numbers reported where they are.
#include <gtest/gtest.h>

#include <cstring>

#include "synthetic.hpp"
#include "tess/nn/sampler.hpp"
#include "tess/nn/sharded.hpp"
#include "tess/nn/train.hpp"
#include "test_util.hpp"

namespace tess::nn {
namespace {

using test::expect_error;
using test::small_config;
using test::smooth_demos;
using test::tiny_schedule;

uint64_t hash_floats(const float* p, size_t n) {
  uint64_t h = 1469598103934665603ull;
  for (size_t i = 0; i < n; ++i) {
    uint32_t bits;
    std::memcpy(&bits, p + i, 4);
    h = (h ^ bits) * 1099511628211ull;
  }
  return h;
}

double mean_of(const std::vector<float>& v, size_t from, size_t to) {
  double s = 0;
  for (size_t i = from; i < to; ++i) s += v[i];
  return s / static_cast<double>(to - from);
}

TEST(Train, OverfitsTinyDatasetAndSamplerReproducesIt) {
  PolicyConfig c = small_config(2, 4, {2});
  const Dataset data = smooth_demos(c, 2, 24, 1);
  TrainOptions o = tiny_schedule(1500);
  o.time = TimeSampling::Beta;
  const Policy trained = train_policy(data, c, o);
  Policy& p = const_cast<Policy&>(trained);
  const double first = mean_of(p.losses, 0, 20),
               last = mean_of(p.losses, p.losses.size() - 100, p.losses.size());
  EXPECT_LT(last, 0.03 * first) << "first " << first << " last " << last;
  EXPECT_LT(last, 0.08);
  // Sampled chunks follow the training actions (padded past the end).
  Rng rng(5);
  double worst = 0, sum = 0;
  for (int d = 0; d < 2; ++d)
    for (int s : {0, 7, 15, 23}) {
      const Demo& demo = data.demos[d];
      const Eigen::MatrixXf chunk =
          sample_chunk(p, demo.obs.col(s), demo.proprio.col(s), demo.instruction, rng);
      ASSERT_EQ(chunk.rows(), 7);
      ASSERT_EQ(chunk.cols(), 16);
      for (int k = 0; k < 16; ++k) {
        const Eigen::VectorXf err =
            (chunk.col(k) - demo.actions.col(std::min(s + k, 23))).cwiseAbs();
        worst = std::max(worst, static_cast<double>(err.maxCoeff()));
        sum += err.sum();
      }
    }
  const double mean = sum / (2 * 4 * 16 * 7);
  EXPECT_LT(worst, 0.2) << "largest action error, mean " << mean << ", last loss " << last;
  EXPECT_LT(mean, 0.03);
  // The chunk follows the conditioning: demo 1's inputs do not give demo 0's actions.
  const Eigen::MatrixXf other = sample_chunk(
      p, data.demos[1].obs.col(0), data.demos[1].proprio.col(0), data.demos[1].instruction, rng);
  EXPECT_GT((other - data.demos[0].actions.leftCols(16)).cwiseAbs().mean(), 0.2);
}

TEST(Train, SameSeedSameBitsOtherSeedOtherBits) {
  const PolicyConfig c = small_config(2, 4, {2, 3});
  const Dataset data = smooth_demos(c, 3, 10, 2);
  TrainOptions o;
  o.steps = 20;
  o.batch = 8;
  o.seed = 11;
  const Policy a = train_policy(data, c, o), b = train_policy(data, c, o);
  const uint64_t ha = hash_floats(a.model->params().value.data(), a.model->params().size());
  const uint64_t hb = hash_floats(b.model->params().value.data(), b.model->params().size());
  EXPECT_EQ(ha, hb);
  EXPECT_EQ(a.losses, b.losses);
  o.seed = 12;
  const Policy d = train_policy(data, c, o);
  EXPECT_NE(hash_floats(d.model->params().value.data(), d.model->params().size()), ha);
}

// obs_noise moves the tokens' positions (their first 3 numbers) in every window, so a policy
// trained with it learns to discount them: moving the positions changes its chunks far less than
// a clean policy's, and 0 is the same as no noise, bit for bit.
TEST(Train, ObsNoiseTeachesThePolicyToDiscountPositions) {
  const PolicyConfig c = small_config(2, 4, {2});
  const Dataset data = smooth_demos(c, 2, 24, 1);
  TrainOptions o = tiny_schedule(800);
  Policy clean = train_policy(data, c, o);
  o.obs_noise = 0;
  EXPECT_EQ(train_policy(data, c, o).model->params().value, clean.model->params().value);
  o.obs_noise = 1.0;
  Policy noisy = train_policy(data, c, o);
  // How far the chunks move when every position moves by 0.3 (same flow noise for both).
  auto sensitivity = [&](Policy& p) {
    double sum = 0;
    for (const Demo& d : data.demos)
      for (int s : {0, 7, 15}) {
        Eigen::MatrixXf moved = d.obs.col(s);
        for (int t = 0; t < c.obs_tokens; ++t) moved.middleRows(t * c.obs_dim, 3).array() += 0.3f;
        Rng a(5), b(5);
        sum += (sample_chunk(p, d.obs.col(s), d.proprio.col(s), d.instruction, a) -
                sample_chunk(p, moved, d.proprio.col(s), d.instruction, b))
                   .cwiseAbs()
                   .mean();
      }
    return sum / 6;
  };
  const double from_clean = sensitivity(clean), from_noisy = sensitivity(noisy);
  EXPECT_LT(from_noisy, 0.5 * from_clean) << "clean " << from_clean << ", noisy " << from_noisy;
}

TEST(Train, FinetuneContinuesAndFreezes) {
  const PolicyConfig c = small_config(2, 4, {2});
  const Dataset data = smooth_demos(c, 2, 12, 3);
  TrainOptions o;
  o.steps = 30;
  o.batch = 8;
  o.ema = 0.9;
  Policy p = train_policy(data, c, o);
  EXPECT_EQ(p.optimizer.step, 30);
  EXPECT_EQ(p.ema.size(), p.model->params().value.size());
  const Eigen::VectorXf before = p.model->params().value;
  const Eigen::VectorXf mean_before = p.norm.action.mean;
  // New data with other statistics: the normalisation must stay that of the first training.
  Dataset other = smooth_demos(c, 2, 12, 4);
  for (Demo& d : other.demos) d.actions *= 0.5f;
  o.steps = 10;
  o.freeze = {"obs.", "qformer."};
  int reports = 0;
  o.progress_every = 5;
  o.progress = [&](const TrainProgress& pr) {
    ++reports;
    EXPECT_TRUE(std::isfinite(pr.loss));
    EXPECT_EQ(pr.steps, 10);
  };
  finetune(p, other, o);
  EXPECT_EQ(reports, 2);
  EXPECT_EQ(p.optimizer.step, 40);
  EXPECT_EQ(p.losses.size(), 40u);
  EXPECT_EQ(p.norm.action.mean, mean_before);
  const Eigen::VectorXf& after = p.model->params().value;
  for (const ParamEntry& e : p.model->params().entries()) {
    const float moved =
        (after - before)
            .segment(static_cast<Eigen::Index>(e.offset), static_cast<Eigen::Index>(e.size()))
            .norm();
    const bool frozen = e.name.rfind("obs.", 0) == 0 || e.name.rfind("qformer.", 0) == 0;
    if (frozen) {
      EXPECT_EQ(moved, 0.0f) << e.name;
    } else {
      EXPECT_GT(moved, 0.0f) << e.name;
    }
  }
}

TEST(Train, ScheduleWarmsUpThenDecays) {
  EXPECT_NEAR(schedule_lr(0, 100, 10, 1.0, 0.0), 0.1, 1e-12);
  EXPECT_NEAR(schedule_lr(9, 100, 10, 1.0, 0.0), 1.0, 1e-12);
  EXPECT_NEAR(schedule_lr(10, 100, 10, 1.0, 0.0), 1.0, 1e-12);
  EXPECT_NEAR(schedule_lr(55, 100, 10, 1.0, 0.0), 0.5, 1e-12);
  EXPECT_NEAR(schedule_lr(100, 100, 10, 1.0, 0.1), 0.1, 1e-12);
}

TEST(Train, BadDataIsNamed) {
  const PolicyConfig c = small_config(2, 4, {2});
  Dataset data = smooth_demos(c, 2, 6, 5);
  TrainOptions o;
  o.steps = 1;
  data.demos[1].actions(3, 4) = 1.5f;
  expect_error<std::invalid_argument>(
      [&] { train_policy(data, c, o); },
      "policy data: demo 1 action 1.500000 at step 4, dim 3 is outside [-1, 1]");
  data = smooth_demos(c, 2, 6, 5);
  data.demos[0].proprio(2, 3) = std::nanf("");
  expect_error<std::invalid_argument>(
      [&] { train_policy(data, c, o); },
      "policy data: demo 0 proprio has a non-finite value at step 3, dim 2");
  data = smooth_demos(c, 2, 6, 5);
  data.demos[1].instruction = {2};
  EXPECT_THROW(train_policy(data, c, o), std::invalid_argument);
}

TEST(Train, NonFiniteWeightsAreReportedWithLayerAndStep) {
  const PolicyConfig c = small_config(2, 4, {2});
  const Dataset data = smooth_demos(c, 2, 6, 6);
  TrainOptions o;
  o.steps = 2;
  o.batch = 4;
  Policy p = train_policy(data, c, o);
  for (const ParamEntry& e : p.model->params().entries())
    if (e.name == "qformer.0.cross.v.weight")
      p.model->params().value[static_cast<Eigen::Index>(e.offset)] = NAN;
  expect_error<NonFiniteError>([&] { finetune(p, data, o); },
                               "training step 0: non-finite value nan in qformer.0 output");
}

// Two models with the same weights; b's loss and gradient must match a's.
void expect_same_gradient(const Model<float>& a, float la, const Model<float>& b, float lb) {
  EXPECT_NEAR(la, lb, 1e-5 * la);
  EXPECT_LT((a.params().grad - b.params().grad).norm(), 1e-5 * a.params().grad.norm());
  EXPECT_GT(a.params().grad.norm(), 0.0f);
}

TEST(Train, ShardedGradientMatchesOneThread) {
  const PolicyConfig c = small_config(3, 4, {2, 3});
  Model<float> one(c), two(c);
  Rng rng(31);
  one.init(rng);
  two.params().value = one.params().value;
  const FlowBatch<float> fb =
      test::to_float(test::random_batch(c, 7, rng));  // unequal shards of 3 and 4
  const float l1 = ShardedGradient(one, 1).compute(fb), l2 = ShardedGradient(two, 2).compute(fb);
  expect_same_gradient(one, l1, two, l2);
}

TEST(Train, MicroBatchesMatchOnePass) {
  const PolicyConfig c = small_config(3, 4, {2, 3});
  Model<float> whole(c), one(c), two(c);
  Rng rng(32);
  whole.init(rng);
  one.params().value = two.params().value = whole.params().value;
  // One thread: two full micro-batches and a short one; two threads: a full and a short one each.
  const FlowBatch<float> fb =
      test::to_float(test::random_batch(c, 2 * ShardedGradient::kMicroBatch + 5, rng));
  whole.params().grad.setZero();
  const float l = whole.loss(fb);
  whole.backward(fb);
  expect_same_gradient(whole, l, one, ShardedGradient(one, 1).compute(fb));
  expect_same_gradient(whole, l, two, ShardedGradient(two, 2).compute(fb));
}

TEST(Train, TwoThreadsAreReproducible) {
  const PolicyConfig c = small_config(2, 4, {2});
  const Dataset data = smooth_demos(c, 3, 10, 8);
  TrainOptions o;
  o.steps = 10;
  o.batch = 9;
  o.threads = 2;
  const Policy a = train_policy(data, c, o), b = train_policy(data, c, o);
  EXPECT_EQ(a.model->params().value, b.model->params().value);
  o.threads = 1;
  const Policy one = train_policy(data, c, o);
  for (size_t i = 0; i < one.losses.size(); ++i)
    EXPECT_NEAR(a.losses[i], one.losses[i], 1e-4 * one.losses[i]) << "step " << i;
}

TEST(Train, SamplingOnTwoThreadsMatchesOne) {
  const PolicyConfig c = small_config(2, 4, {2});
  const Dataset data = smooth_demos(c, 3, 6, 9);
  TrainOptions o;
  o.steps = 3;
  o.batch = 4;
  Policy p = train_policy(data, c, o);
  Eigen::MatrixXf obs(8, 5), proprio(9, 5);
  std::vector<int> instr;
  for (int b = 0; b < 5; ++b) {
    obs.col(b) = data.demos[b % 3].obs.col(b);
    proprio.col(b) = data.demos[b % 3].proprio.col(b);
    instr.push_back(data.demos[b % 3].instruction[0]);
  }
  Rng r1(3), r2(3);
  SampleOptions so;
  const Eigen::MatrixXf one = sample_chunk(p, obs, proprio, instr, r1, so);
  so.threads = 2;
  const Eigen::MatrixXf two = sample_chunk(p, obs, proprio, instr, r2, so);
  EXPECT_LT((one - two).cwiseAbs().maxCoeff(), 1e-4f);
  // Items are independent: item 0 alone, with the same first noise draws, gives the same chunk.
  Rng r3(3);
  const Eigen::MatrixXf alone = sample_chunk(p, obs.col(0), proprio.col(0), {instr[0]}, r3);
  EXPECT_LT((alone - one.leftCols(16)).cwiseAbs().maxCoeff(), 1e-4f);
  obs(3, 2) = INFINITY;
  expect_error<std::invalid_argument>(
      [&] { sample_chunk(p, obs, proprio, instr, r3); },
      "policy observation: obs has a non-finite value at item 2, dim 3");
  EXPECT_GT((one.leftCols(16) - one.middleCols(16, 16)).norm(), 1e-3f);
}

}  // namespace
}  // namespace tess::nn
