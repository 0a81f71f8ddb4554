// The pretrained pose encoder: its convolution, soft-argmax and the whole network against finite
// differences, and pretraining that locates a coloured square it was never shown at that place.
#include <gtest/gtest.h>

#include "tess/nn/pose_encoder.hpp"
#include "tess/nn/spatial_softmax.hpp"
#include "test_util.hpp"

namespace tess::nn {
namespace {

using test::fd_rel_error;
using test::MatD;
using test::random_mat;

TEST(PoseEncoder, ConvolutionGradientAndTaps) {
  Rng rng(11);
  Params<double> p;
  Conv3x3s2<double> conv(p, "conv", 2, 3, 5, 4);
  p.allocate();
  conv.init(rng);
  const int B = 2;
  MatD X = random_mat(rng, 2, B * 5 * 4), R = random_mat(rng, 3, B * 3 * 2), Y, dX;
  conv.forward(X, Y);
  ASSERT_EQ(Y.cols(), R.cols());
  p.grad.setZero();
  conv.backward(R, &dX);
  auto loss = [&] {
    MatD y;
    conv.forward(X, y);
    return y.cwiseProduct(R).sum();
  };
  EXPECT_LT(fd_rel_error(X.data(), X.size(), loss, dX.data()), 1e-6) << "input gradient";
  EXPECT_LT(fd_rel_error(p.value.data(), p.value.size(), loss, p.grad.data()), 1e-6) << "weights";

  // Output pixel (1, 1) of item 1 sees input rows 1..3 and columns 1..3 of that item; its
  // centre tap is input pixel (2, 2).
  MatD one = MatD::Zero(2, B * 20), y;
  one(1, 20 + 2 * 4 + 2) = 1.0;
  p.value.setZero();
  p.value[(4 * 2 + 1) * 3] =
      1.0;  // W(0, tap 4 of input channel 1): output channel 0 reads the centre
  conv.forward(one, y);
  EXPECT_EQ(y(0, 6 + 1 * 2 + 1), 1.0);
  EXPECT_EQ(y.sum(), 1.0);
}

TEST(PoseEncoder, SpatialSoftmaxGradientAndKeypoint) {
  Rng rng(10);
  SpatialSoftmax<double> ss(3, 4);
  MatD A = random_mat(rng, 2, 2 * 12, 2.0), R = random_mat(rng, 4, 2), out;
  ss.forward(A, out);
  MatD dA = MatD::Zero(A.rows(), A.cols());
  ss.backward_add(out, R, dA);
  auto loss = [&] {
    MatD o;
    ss.forward(A, o);
    return o.cwiseProduct(R).sum();
  };
  EXPECT_LT(fd_rel_error(A.data(), A.size(), loss, dA.data()), 1e-6);
  // A map peaked at row 2, column 1 of a 3 x 4 image: x = 2 * 1 / 3 - 1, y = 1.
  MatD peak = MatD::Constant(1, 12, -50.0), p;
  peak(0, 2 * 4 + 1) = 50.0;
  SpatialSoftmax<double> one(3, 4);
  one.forward(peak, p);
  EXPECT_NEAR(p(0, 0), -1.0 / 3.0, 1e-9);
  EXPECT_NEAR(p(1, 0), 1.0, 1e-9);
}

TEST(PoseEncoder, NetworkGradient) {
  PoseEncoderConfig cfg;
  cfg.height = 9, cfg.width = 8, cfg.channels = 3, cfg.features = 2, cfg.hidden = 5,
  cfg.targets = 3;
  Params<double> p;
  PoseNet<double> net(p, cfg);
  p.allocate();
  Rng rng(17);
  net.init(rng);
  for (Eigen::Index i = 0; i < p.value.size(); ++i) p.value[i] += 0.3 * rng.normal();  // biases too
  const int B = 2, pixels = cfg.out_height() * cfg.out_width();
  std::vector<uint8_t> images(static_cast<size_t>(cfg.cameras * B * cfg.height * cfg.width * 3));
  for (uint8_t& v : images) v = static_cast<uint8_t>(rng.below_modulo(256));
  std::vector<MatD> cols(2, MatD(27, B * pixels));
  for (int c = 0; c < 2; ++c)
    for (int b = 0; b < B; ++b)
      im2col_3x3_stride2(
          images.data() + static_cast<size_t>((c * B + b) * cfg.height * cfg.width * 3), cfg.height,
          cfg.width, cols[static_cast<size_t>(c)], b * pixels);
  const MatD R = random_mat(rng, cfg.targets, B);
  MatD out;
  net.forward(cols, out);
  p.grad.setZero();
  net.backward(R);
  auto loss = [&] {
    MatD o;
    net.forward(cols, o);
    return o.cwiseProduct(R).sum();
  };
  for (const ParamEntry& e : p.entries()) {
    const Vec<double> g =
        p.grad.segment(static_cast<Eigen::Index>(e.offset), static_cast<Eigen::Index>(e.size()));
    EXPECT_LT(fd_rel_error(p.value.data() + e.offset, static_cast<Eigen::Index>(e.size()), loss,
                           g.data()),
              1e-6)
        << e.name;
    EXPECT_GT(g.norm(), 0.0) << e.name << " got no gradient";
  }

  // With the keypoints' cross-entropy: both supervised channels of both cameras, one target out
  // of view, the others at random places.
  std::vector<KeypointTarget> kt;
  for (int i = 0; i < B * 2 * 2; ++i)
    kt.push_back(i == 3
                     ? KeypointTarget{}
                     : keypoint_target(cfg, rng.uniform() * cfg.width, rng.uniform() * cfg.height));
  auto with_keypoints = [&] {
    MatD o;
    net.forward(cols, o);
    return o.cwiseProduct(R).sum() + net.keypoint_loss(kt.data(), 2, 0.7);
  };
  const double first = with_keypoints();
  p.grad.setZero();
  net.backward(R);
  EXPECT_LT(fd_rel_error(p.value.data(), p.value.size(), with_keypoints, p.grad.data()), 1e-6);
  EXPECT_EQ(with_keypoints(), first);
  // A forward without keypoint_loss forgets its gradient.
  net.forward(cols, out);
  p.grad.setZero();
  net.backward(R);
  EXPECT_LT(fd_rel_error(p.value.data(), p.value.size(), loss, p.grad.data()), 1e-6);
  EXPECT_THROW(net.keypoint_loss(kt.data(), 3, 1.0),
               std::invalid_argument);  // more than the 2 channels
}

// The four cells' weights put the keypoint on the point itself: cell (r, c) of the middle map is
// centred on input pixel (4r, 4c), whose centre is at (4c + 0.5, 4r + 0.5) in sim::project's
// pixels.
TEST(PoseEncoder, KeypointTargetIsBilinearAroundThePoint) {
  PoseEncoderConfig cfg;  // 84 x 84: a 21 x 21 middle map
  const KeypointTarget t = keypoint_target(cfg, 10.5, 30.0);
  ASSERT_TRUE(t.visible());
  double r = 0, c = 0, sum = 0;
  for (int j = 0; j < 4; ++j) {
    sum += t.weight[static_cast<size_t>(j)];
    r += t.weight[static_cast<size_t>(j)] * (t.cell[static_cast<size_t>(j)] / 21);
    c += t.weight[static_cast<size_t>(j)] * (t.cell[static_cast<size_t>(j)] % 21);
  }
  EXPECT_NEAR(sum, 1.0, 1e-6);
  EXPECT_NEAR(c, 10.0 / 4, 1e-6);
  EXPECT_NEAR(r, 29.5 / 4, 1e-6);
  EXPECT_EQ(keypoint_target(cfg, 0.2, 0.2).cell[0], 0);  // clamped into the first cell
  EXPECT_EQ(keypoint_target(cfg, 83.9, 83.9).cell[3], 21 * 21 - 1);
  EXPECT_FALSE(keypoint_target(cfg, -1, 5).visible());
  EXPECT_FALSE(keypoint_target(cfg, 5, 84).visible());
  // keypoint_pixel takes the keypoint those weights make, in [-1, 1], back to the point.
  const std::array<double, 2> back = keypoint_pixel(cfg, 2 * c / 20 - 1, 2 * r / 20 - 1);
  EXPECT_NEAR(back[0], 10.5, 1e-5);
  EXPECT_NEAR(back[1], 30.0, 1e-5);
}

TEST(PoseEncoder, Im2colPadsWithZeroAndCentresPixels) {
  const uint8_t image[2 * 2 * 3] = {255, 255, 255, 0, 0, 0, 0, 0, 0, 0, 0, 0};
  Mat<float> X(27, 1);
  im2col_3x3_stride2(image, 2, 2, X, 0);
  EXPECT_EQ(X(0, 0), 0.0f);       // the padded corner
  EXPECT_EQ(X(4 * 3, 0), 0.5f);   // the centre tap sees the white pixel
  EXPECT_EQ(X(5 * 3, 0), -0.5f);  // its black right neighbour
}

// Frames with one red square on grey, the target its centre: trained on squares in most places,
// the encoder finds the square in held-out frames to within a pixel or two.
TEST(PoseEncoder, PretrainingLocatesAnObjectInHeldOutFrames) {
  PoseEncoderConfig cfg;
  cfg.height = cfg.width = 24, cfg.cameras = 1, cfg.channels = 8, cfg.features = 8, cfg.hidden = 32,
  cfg.targets = 2;
  cfg.steps = 600, cfg.batch = 16, cfg.lr = 3e-3;
  const int S = 4, frames = 200;
  std::vector<std::vector<uint8_t>> images;
  Eigen::MatrixXf targets(2, frames);
  std::vector<char> heldout(frames);
  Rng rng(13);
  for (int i = 0; i < frames; ++i) {
    std::vector<uint8_t> img(static_cast<size_t>(cfg.height * cfg.width * 3), 128);
    const int x0 = static_cast<int>(rng.below_modulo(cfg.width - S)),
              y0 = static_cast<int>(rng.below_modulo(cfg.height - S));
    for (int y = y0; y < y0 + S; ++y)
      for (int x = x0; x < x0 + S; ++x) {
        uint8_t* px = img.data() + (y * cfg.width + x) * 3;
        px[0] = 230, px[1] = 20, px[2] = 20;
      }
    images.push_back(std::move(img));
    targets(0, i) = x0 + S / 2.0f, targets(1, i) = y0 + S / 2.0f;
    heldout[static_cast<size_t>(i)] = i % 5 == 0;
  }
  std::vector<CameraFrame> fr;
  for (const auto& img : images) fr.push_back({img.data()});
  PoseEncoder enc(cfg);
  const PoseFit fit = train_pose_encoder(enc, fr, targets, heldout);
  ASSERT_EQ(fit.losses.size(), 600u);
  EXPECT_LT(fit.losses.back(), 0.1 * fit.losses.front());
  EXPECT_LT(fit.heldout_rms.maxCoeff(), 1.5f)
      << fit.heldout_rms.transpose();  // pixels; the spread is about 6

  // A copy encodes the same numbers.
  PoseEncoder copy(enc);
  EXPECT_EQ(copy.encode({images[0].data()}, 1), enc.encode({images[0].data()}, 1));

  // Supervised, channel 0's softmax learns to sit on the square in held-out frames: its
  // cross-entropy comes close to the target's own entropy (the least it can be), far from a
  // flat map's over the 6 x 6 middle map.
  KeypointSupervision ks;
  ks.channels = 1;
  ks.weight = 1;
  for (int i = 0; i < frames; ++i)
    ks.targets.push_back(keypoint_target(cfg, targets(0, i), targets(1, i)));
  PoseEncoder supervised(cfg);
  const PoseFit sfit = train_pose_encoder(supervised, fr, targets, heldout, {}, &ks);
  ASSERT_EQ(sfit.keypoint_losses.size(), 600u);
  EXPECT_LT(sfit.heldout_rms.maxCoeff(), 1.5f) << sfit.heldout_rms.transpose();
  double excess = 0, flat = 0;  // over the target's entropy, held out
  int n = 0;
  for (int i = 0; i < frames; i += 5, ++n) {
    const KeypointTarget& t = ks.targets[static_cast<size_t>(i)];
    double entropy = 0;
    for (float w : t.weight) entropy -= w > 0 ? w * std::log(w) : 0;
    Mat<float> cols(27, cfg.out_height() * cfg.out_width()), o;
    im2col_3x3_stride2(images[static_cast<size_t>(i)].data(), cfg.height, cfg.width, cols, 0);
    supervised.net().forward({cols}, o);
    excess += supervised.net().keypoint_loss(&t, 1, 1.0f) - entropy;
    flat += std::log(36.0) - entropy;
  }
  EXPECT_LT(excess / n, 0.1 * flat / n) << "a flat map's: " << flat / n;
  ks.targets.pop_back();  // one target short
  EXPECT_THROW(train_pose_encoder(supervised, fr, targets, heldout, {}, &ks),
               std::invalid_argument);
}

// Draw weights choose the frames of every batch: with all of it on one frame, the encoder fits
// that frame alone and does not learn to find the square elsewhere.
TEST(PoseEncoder, DrawWeightsChooseTheTrainingFrames) {
  PoseEncoderConfig cfg;
  cfg.height = cfg.width = 24, cfg.cameras = 1, cfg.channels = 8, cfg.features = 8, cfg.hidden = 32,
  cfg.targets = 2;
  cfg.steps = 300, cfg.batch = 16, cfg.lr = 3e-3;
  const int frames = 40;
  std::vector<std::vector<uint8_t>> images;
  Eigen::MatrixXf targets(2, frames);
  std::vector<char> heldout(frames);
  for (int i = 0; i < frames; ++i) {
    std::vector<uint8_t> img(static_cast<size_t>(cfg.height * cfg.width * 3), 128);
    const int x0 = i % 20, y0 = (7 * i) % 20;
    for (int y = y0; y < y0 + 4; ++y)
      for (int x = x0; x < x0 + 4; ++x) img[static_cast<size_t>((y * cfg.width + x) * 3)] = 230;
    images.push_back(std::move(img));
    targets(0, i) = x0 + 2.0f, targets(1, i) = y0 + 2.0f;
    heldout[static_cast<size_t>(i)] = i % 5 == 0;
  }
  std::vector<CameraFrame> fr;
  for (const auto& img : images) fr.push_back({img.data()});
  std::vector<double> weights(frames, 0.0);
  weights[3] = 1;
  PoseEncoder one(cfg), all(cfg);
  const PoseFit fit = train_pose_encoder(one, fr, targets, heldout, {}, nullptr, weights);
  const PoseFit even = train_pose_encoder(all, fr, targets, heldout);
  EXPECT_LT(fit.losses.back(), 1e-3 * fit.losses.front());
  EXPECT_GT(fit.heldout_rms.maxCoeff(), 2 * even.heldout_rms.maxCoeff())
      << fit.heldout_rms.transpose() << " against " << even.heldout_rms.transpose();
  // Uniform weights draw every frame alike, though not the unweighted draw's stream.
  PoseEncoder uniform(cfg);
  const PoseFit ufit = train_pose_encoder(uniform, fr, targets, heldout, {}, nullptr,
                                          std::vector<double>(frames, 2.0));
  EXPECT_LT(ufit.heldout_rms.maxCoeff(), 0.5 * fit.heldout_rms.maxCoeff());

  weights.pop_back();  // one short
  EXPECT_THROW(train_pose_encoder(one, fr, targets, heldout, {}, nullptr, weights),
               std::invalid_argument);
  weights.assign(frames, 0.0);
  weights[0] = 1;  // held out, so no training frame can be drawn
  EXPECT_THROW(train_pose_encoder(one, fr, targets, heldout, {}, nullptr, weights),
               std::invalid_argument);
  weights[1] = -1;
  EXPECT_THROW(train_pose_encoder(one, fr, targets, heldout, {}, nullptr, weights),
               std::invalid_argument);
}

TEST(PoseEncoder, RejectsBadConfigAndInputs) {
  PoseEncoderConfig cfg;
  EXPECT_THROW(PoseEncoder{cfg}, std::invalid_argument);  // targets 0
  cfg.targets = 3;
  PoseEncoder enc(cfg);
  EXPECT_THROW(enc.encode({nullptr}, 1), std::invalid_argument);
  const std::vector<uint8_t> img(84 * 84 * 3);
  EXPECT_THROW(enc.encode({img.data(), nullptr}, 1), std::invalid_argument);
  EXPECT_THROW(
      train_pose_encoder(enc, {{img.data(), img.data()}}, Eigen::MatrixXf::Zero(2, 1), {0}),
      std::invalid_argument);
}

}  // namespace
}  // namespace tess::nn
