// The pose encoder trained with the policy: the gradient carried into its weights against finite
// differences of the whole loss, threads that split the batch, training that resumes to the same
// bits with the encoder's weights and optimizer, and bad inputs named.
#include <gtest/gtest.h>

#include <filesystem>

#include "synthetic.hpp"
#include "tess/nn/batch.hpp"
#include "tess/nn/checkpoint.hpp"
#include "tess/nn/encoder_training.hpp"
#include "tess/nn/observation.hpp"
#include "tess/nn/sharded.hpp"
#include "tess/nn/train.hpp"
#include "test_util.hpp"

namespace tess::nn {
namespace {

namespace fs = std::filesystem;

constexpr int kSide = 8;  // camera size of the tiny encoder

PolicyConfig pose_policy() {
  PolicyConfig c = test::small_config(2, kPoseDim, {2});
  c.relative_positions = true;
  return c;
}

std::shared_ptr<PoseEncoder> tiny_encoder(const PolicyConfig& c) {
  PoseEncoderConfig ec;
  ec.height = ec.width = kSide;
  ec.channels = 3, ec.features = 3, ec.hidden = 8, ec.targets = c.obs_tokens * c.obs_dim;
  ec.seed = 7;
  auto e = std::make_shared<PoseEncoder>(ec);
  e->targets.mean.setConstant(0.1f);
  e->targets.scale.setConstant(0.5f);
  return e;
}

// Smooth demos given random frames, whose observations are the encoder's estimates of them.
Dataset framed_demos(const PolicyConfig& c, const PoseEncoder& e, int demos, int T) {
  Dataset data = test::smooth_demos(c, demos, T, 3);
  Rng rng(11);
  const size_t frame = static_cast<size_t>(kSide) * kSide * 3;
  for (Demo& d : data.demos) {
    d.frames.resize(2 * frame * static_cast<size_t>(T));
    for (uint8_t& px : d.frames) px = static_cast<uint8_t>(rng.below_modulo(256));
    // encode() takes each camera's frames consecutively; the demo interleaves them per step.
    for (int t = 0; t < T; ++t) {
      const uint8_t* step = d.frames.data() + 2 * frame * static_cast<size_t>(t);
      d.obs.col(t) = e.encode({step, step + frame}, 1).col(0);
    }
  }
  return data;
}

// A tiny pose policy, its encoder and framed demos, and the flow loss of one batch with the
// encoder's estimates as its observations (the same flow noise and time every call).
class OneBatch : public ::testing::Test {
 protected:
  OneBatch() : c(pose_policy()), enc(tiny_encoder(c)), data(framed_demos(c, *enc, 2, 6)), model(c) {
    Rng init(2);
    model.init(init, 1.0);
    norm = compute_normalization(data, c);
  }

  // With `dobs`, also the loss's gradient with respect to the normalised observation tokens.
  float loss(EncoderTraining& et, int threads, Mat<float>* dobs) {
    BatchBuilder builder(c, norm);
    Rng rng(5);
    FlowBatch<float>& fb =
        builder.build(data, picked, rng, TimeSampling::Uniform, &et.estimate(data, picked));
    ShardedGradient g(model, threads);
    return g.compute(fb, dobs);
  }

  // The flow loss plus the supervision's at step 3, and their gradient in enc->params().grad.
  double total_loss(EncoderTraining& et) {
    Mat<float> dobs;
    const double flow = loss(et, 1, &dobs);
    return flow + et.backward(dobs, 3);
  }

  // Along the gradient, the loss changes by |g| per unit step (the step is a small fraction of
  // the weights, and float resolves the change to far better than the tolerance).
  void expect_gradient_matches(EncoderTraining& et) {
    total_loss(et);
    const Eigen::VectorXf g = enc->params().grad;
    ASSERT_GT(g.norm(), 0.0f);
    const Eigen::VectorXf w = enc->params().value, dir = g / g.norm();
    const float eps = 2e-3f;
    enc->params().value = w + eps * dir;
    const double up = total_loss(et);
    enc->params().value = w - eps * dir;
    const double down = total_loss(et);
    enc->params().value = w;
    EXPECT_NEAR((up - down) / (2 * eps), g.norm(), 0.03 * g.norm());
    // Each camera's convolutions and the head all receive some of it.
    for (const ParamEntry& e : enc->params().entries())
      EXPECT_GT(g.segment(static_cast<Eigen::Index>(e.offset), static_cast<Eigen::Index>(e.size()))
                    .norm(),
                0.0f)
          << e.name;
  }

  PolicyConfig c;
  std::shared_ptr<PoseEncoder> enc;
  Dataset data;
  Model<float> model;
  Normalization norm;
  std::vector<Window> picked{{0, 0}, {0, 3}, {1, 1}, {1, 5}, {0, 4}, {1, 2}};
};

TEST_F(OneBatch, EncoderGradientMatchesFiniteDifferencesOfThePolicyLoss) {
  EncoderTraining et(*enc, c, norm, data, 1);
  expect_gradient_matches(et);
}

// The pretraining's regression kept beside the flow loss: its gradient adds to the flow's, and
// a step draws the same frames every time (a resumed run draws what the interrupted one would).
TEST_F(OneBatch, SupervisedEncoderGradientMatchesFiniteDifferences) {
  PoseSupervision sup;
  sup.batch = 3;
  sup.weight = 0.5f;
  for (int t = 0; t < 4; ++t) {
    const uint8_t* step = data.demos[0].frames.data() + 2 * kSide * kSide * 3 * t;
    sup.frames.push_back({step, step + kSide * kSide * 3});
  }
  Rng rng(9);
  sup.targets = Eigen::MatrixXf::NullaryExpr(c.obs_tokens * c.obs_dim, 4,
                                             [&] { return static_cast<float>(rng.normal()); });
  EncoderTraining plain(*enc, c, norm, data, 1);
  EncoderTraining supervised(*enc, c, norm, data, 1, &sup, 4);
  Mat<float> dobs;
  loss(plain, 1, &dobs);
  EXPECT_EQ(plain.backward(dobs, 3), 0.0);
  const Eigen::VectorXf g_plain = enc->params().grad;
  loss(supervised, 1, &dobs);
  const double at3 = supervised.backward(dobs, 3);
  EXPECT_GT(at3, 0.0);
  EXPECT_GT((enc->params().grad - g_plain).norm(), 1e-3f * g_plain.norm());
  loss(supervised, 1, &dobs);
  EXPECT_EQ(supervised.backward(dobs, 3), at3);
  expect_gradient_matches(supervised);
}

// Random shifts: the estimates of shifted frames differ from the plain ones, and a step's shifts
// are the same every time it is drawn.
TEST_F(OneBatch, ShiftedFramesAreDrawnFromTheStep) {
  EncoderTraining et(*enc, c, norm, data, 1);
  const Eigen::MatrixXf plain = et.estimate(data, picked);
  const Eigen::MatrixXf at1 = et.estimate(data, picked, 2, 1);
  EXPECT_FALSE(at1.isApprox(plain, 1e-4f));
  EXPECT_EQ(et.estimate(data, picked, 2, 1), at1);
  EXPECT_FALSE(et.estimate(data, picked, 2, 2).isApprox(at1, 1e-4f));
  EXPECT_EQ(et.estimate(data, picked, 0, 1), plain);
  test::expect_error<std::invalid_argument>([&] { et.estimate(data, picked, -1, 0); },
                                            "negative shift");
}

TEST_F(OneBatch, EncoderOnTwoThreadsMatchesOne) {
  Mat<float> dobs1, dobs2;
  EncoderTraining one(*enc, c, norm, data, 1);
  const float l1 = loss(one, 1, &dobs1);
  const Eigen::MatrixXf est1 = one.estimate(data, picked);
  one.backward(dobs1);
  const Eigen::VectorXf g1 = enc->params().grad;
  EncoderTraining two(*enc, c, norm, data, 2);
  const float l2 = loss(two, 2, &dobs2);
  EXPECT_TRUE(two.estimate(data, picked).isApprox(est1, 1e-6f));
  two.backward(dobs2);
  EXPECT_NEAR(l1, l2, 1e-5f);
  EXPECT_TRUE(dobs2.isApprox(dobs1, 1e-4f));
  EXPECT_TRUE(enc->params().grad.isApprox(g1, 1e-4f));
}

struct Stopped {};

TEST(EncoderTraining, TrainsACopyAndResumesToTheSameBits) {
  const PolicyConfig c = pose_policy();
  const std::shared_ptr<const PoseEncoder> pretrained = tiny_encoder(c);
  const Dataset data = framed_demos(c, *pretrained, 3, 8);
  const fs::path dir = fs::temp_directory_path() / ("tess_enc_train_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  TrainOptions o;
  o.steps = 12;
  o.batch = 4;
  o.lr = 1e-3;
  o.encoder_lr = 1e-3;
  o.threads = 2;
  const Policy whole = train_policy(data, c, o, pretrained);
  ASSERT_TRUE(whole.pose_encoder);
  EXPECT_NE(whole.pose_encoder.get(), pretrained.get()) << "trained in place of a copy";
  EXPECT_NE(whole.pose_encoder->params().value, pretrained->params().value);
  EXPECT_EQ(whole.encoder_optimizer.step, 12);
  // The frozen route keeps the pretrained encoder itself.
  TrainOptions frozen = o;
  frozen.encoder_lr = 0;
  EXPECT_EQ(train_policy(data, c, frozen, pretrained).pose_encoder.get(), pretrained.get());

  o.checkpoint_path = (dir / "p.partial").string();
  o.checkpoint_every = 5;
  o.progress_every = 1;
  o.progress = [](const TrainProgress& p) {
    if (p.step == 8) throw Stopped();
  };
  EXPECT_THROW(train_policy(data, c, o, pretrained), Stopped);
  o.progress = nullptr;
  const Policy again = train_policy(data, c, o, pretrained);
  EXPECT_EQ(again.model->params().value, whole.model->params().value);
  EXPECT_EQ(again.pose_encoder->params().value, whole.pose_encoder->params().value);
  EXPECT_EQ(again.encoder_optimizer.m, whole.encoder_optimizer.m);
  EXPECT_EQ(again.encoder_optimizer.step, whole.encoder_optimizer.step);

  // The trained encoder and its optimizer travel in the policy's checkpoint.
  const std::string file = (dir / "p.tpol").string();
  save_policy(whole, file);
  const Policy loaded = load_policy(file, c);
  EXPECT_EQ(loaded.pose_encoder->params().value, whole.pose_encoder->params().value);
  EXPECT_EQ(loaded.encoder_optimizer.v, whole.encoder_optimizer.v);
  EXPECT_EQ(loaded.encoder_optimizer.step, 12);
  fs::remove_all(dir);
}

TEST(EncoderTraining, BadInputIsNamed) {
  const PolicyConfig c = pose_policy();
  auto enc = tiny_encoder(c);
  Dataset data = framed_demos(c, *enc, 2, 6);
  const Normalization norm = compute_normalization(data, c);
  TrainOptions o;
  o.steps = 2;
  o.batch = 2;
  o.encoder_lr = 1e-3;
  test::expect_error<std::invalid_argument>([&] { train_policy(data, c, o); },
                                            "encoder_lr needs a policy with a pretrained pose");
  data.demos[1].frames.clear();
  test::expect_error<std::invalid_argument>(
      [&] { EncoderTraining(*enc, c, norm, data, 1); },
      "demo 1 has 0 bytes of frames, its 6 steps need 2304 (loaded without images?)");
  const PolicyConfig k = test::small_config(2, kPoseDim + kKeypointDim, {2});
  test::expect_error<std::invalid_argument>([&] { EncoderTraining(*enc, k, norm, data, 1); },
                                            "(keypoints, which are not trained)");
  o.encoder_lr = -1;
  test::expect_error<std::invalid_argument>([&] { train_policy(data, c, o, enc); },
                                            "encoder_lr and encoder_shift must be >= 0");
}

}  // namespace
}  // namespace tess::nn
