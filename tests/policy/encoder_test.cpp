// The frozen encoder: seeded and deterministic, local (a patch only changes its own token),
// position- and camera-aware, and strict about its input.
#include <gtest/gtest.h>

#include "tess/nn/encoder.hpp"
#include "tess/nn/observation.hpp"

namespace tess::nn {
namespace {

std::vector<uint8_t> gradient_image(int h, int w, int shift) {
  std::vector<uint8_t> img(static_cast<size_t>(h) * w * 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c)
        img[(static_cast<size_t>(y) * w + x) * 3 + c] =
            static_cast<uint8_t>((x * 3 + y * 2 + c * 40 + shift) % 256);
  return img;
}

TEST(Encoder, ShapesAndDeterminism) {
  EncoderConfig cfg;
  FrozenEncoder a(cfg), b(cfg);
  EXPECT_EQ(a.tokens(), 72);
  EXPECT_EQ(a.dim(), 64);
  const auto i0 = gradient_image(84, 84, 0), i1 = gradient_image(84, 84, 50);
  const Eigen::MatrixXf fa = a.encode({i0.data(), i1.data()}, 1),
                        fb = b.encode({i0.data(), i1.data()}, 1);
  ASSERT_EQ(fa.rows(), 72 * 64);
  ASSERT_EQ(fa.cols(), 1);
  EXPECT_EQ(fa, fb);
  EXPECT_TRUE(fa.allFinite());
  cfg.seed = 1;
  EXPECT_GT((FrozenEncoder(cfg).encode({i0.data(), i1.data()}, 1) - fa).norm(), 1.0);
}

TEST(Encoder, BatchOfFramesMatchesOneByOne) {
  EncoderConfig cfg;
  cfg.cameras = 1;
  FrozenEncoder enc(cfg);
  auto two = gradient_image(84, 84, 0);
  const auto second = gradient_image(84, 84, 99);
  two.insert(two.end(), second.begin(), second.end());
  const Eigen::MatrixXf both = enc.encode({two.data()}, 2);
  EXPECT_EQ(both.col(1), enc.encode({second.data()}, 1).col(0));
}

TEST(Encoder, PatchChangesOnlyItsToken) {
  EncoderConfig cfg;
  cfg.cameras = 1;
  FrozenEncoder enc(cfg);
  auto img = gradient_image(84, 84, 0);
  const Eigen::MatrixXf before = enc.encode({img.data()}, 1);
  for (int y = 14; y < 28; ++y)  // patch row 1, column 2
    for (int x = 28; x < 42; ++x) img[(static_cast<size_t>(y) * 84 + x) * 3] = 255;
  const Eigen::MatrixXf after = enc.encode({img.data()}, 1);
  for (int k = 0; k < 36; ++k) {
    const float d = (after.col(0).segment(k * 64, 64) - before.col(0).segment(k * 64, 64)).norm();
    if (k == 1 * 6 + 2) {
      EXPECT_GT(d, 0.1f);
    } else {
      EXPECT_EQ(d, 0.0f) << "token " << k;
    }
  }
}

TEST(Encoder, PositionAndCameraAreEncoded) {
  EncoderConfig cfg;
  FrozenEncoder enc(cfg);
  const std::vector<uint8_t> flat(84 * 84 * 3, 128);
  const Eigen::MatrixXf f = enc.encode({flat.data(), flat.data()}, 1);
  // Identical patches: tokens differ by position within a camera and by camera.
  EXPECT_GT((f.col(0).segment(0, 64) - f.col(0).segment(64, 64)).norm(), 0.1f);
  EXPECT_GT((f.col(0).segment(0, 64) - f.col(0).segment(36 * 64, 64)).norm(), 0.1f);
}

TEST(Encoder, RejectsBadInput) {
  EncoderConfig cfg;
  cfg.patch = 10;
  EXPECT_THROW(FrozenEncoder{cfg}, std::invalid_argument);
  FrozenEncoder enc(EncoderConfig{});
  const std::vector<uint8_t> img(84 * 84 * 3, 0);
  EXPECT_THROW(enc.encode({img.data()}, 1), std::invalid_argument);
  EXPECT_THROW(enc.encode({img.data(), nullptr}, 1), std::invalid_argument);
}

TEST(Observation, ModesGiveMatchingConfigs) {
  const FrozenEncoder enc(EncoderConfig{});
  const PolicyConfig rgb = rgb_config(enc, {4, 4, 4});
  EXPECT_EQ(rgb.obs_tokens, 72);
  EXPECT_EQ(rgb.obs_dim, 64);
  const std::vector<uint8_t> img(84 * 84 * 3, 7);
  EXPECT_EQ(enc.encode({img.data(), img.data()}, 1).rows(), rgb.obs_tokens * rgb.obs_dim);
  const PolicyConfig state = state_config(12, {4, 4});
  EXPECT_EQ(state.obs_tokens, 12);
  EXPECT_EQ(state.obs_dim, 7);
  EXPECT_THROW(state_config(0, {4}), std::invalid_argument);
  EXPECT_THROW(state_config(3, {}), std::invalid_argument);
}

}  // namespace
}  // namespace tess::nn
