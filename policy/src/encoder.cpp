// The frozen convolutional patch encoder (see encoder.hpp for why it is random and frozen).
#include "tess/nn/encoder.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "tess/nn/rng.hpp"

namespace tess::nn {

void EncoderConfig::validate() const {
  auto positive = [](int v, const char* name) {
    if (v <= 0)
      throw std::invalid_argument(std::string("encoder config: ") + name +
                                  " must be positive, got " + std::to_string(v));
  };
  positive(height, "height");
  positive(width, "width");
  positive(patch, "patch");
  positive(cameras, "cameras");
  positive(hidden, "hidden");
  positive(features, "features");
  if (height % patch != 0 || width % patch != 0)
    throw std::invalid_argument("encoder config: image " + std::to_string(height) + "x" +
                                std::to_string(width) + " is not a whole number of " +
                                std::to_string(patch) + "-pixel patches");
  if (features % 4 != 0)
    throw std::invalid_argument("encoder config: features must be a multiple of 4 (2-D sinusoids)");
}

FrozenEncoder::FrozenEncoder(const EncoderConfig& cfg) : cfg_(cfg) {
  cfg_.validate();
  Rng rng(cfg.seed);
  const int in = cfg.patch * cfg.patch * 3;
  // He-scaled Gaussian weights keep the ReLU features at unit scale for centred pixels.
  auto gaussian = [&](Eigen::MatrixXf& m, int rows, int cols, double stddev) {
    m.resize(rows, cols);
    for (Eigen::Index i = 0; i < m.size(); ++i)
      m.data()[i] = static_cast<float>(stddev * rng.normal());
  };
  gaussian(w1_, cfg.hidden, in, std::sqrt(2.0 / in) * 2.0);  // x2: pixels span [-0.5, 0.5]
  b1_.resize(cfg.hidden);
  for (int i = 0; i < cfg.hidden; ++i) b1_[i] = static_cast<float>(0.1 * rng.normal());
  gaussian(w2_, cfg.features, cfg.hidden, std::sqrt(1.0 / cfg.hidden));
  gaussian(cam_, cfg.features, cfg.cameras, 0.5);
  // Row sinusoids in the first half of the features, column sinusoids in the second.
  const int rows = cfg.height / cfg.patch, cols = cfg.width / cfg.patch, quarter = cfg.features / 4;
  pos_.resize(cfg.features, rows * cols);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c)
      for (int i = 0; i < quarter; ++i) {
        const double freq = std::pow(100.0, -static_cast<double>(i) / quarter);
        const int k = r * cols + c;
        pos_(i, k) = static_cast<float>(std::sin(r * freq));
        pos_(quarter + i, k) = static_cast<float>(std::cos(r * freq));
        pos_(2 * quarter + i, k) = static_cast<float>(std::sin(c * freq));
        pos_(3 * quarter + i, k) = static_cast<float>(std::cos(c * freq));
      }
}

Eigen::MatrixXf FrozenEncoder::encode(const std::vector<const uint8_t*>& frames, int n) const {
  if (static_cast<int>(frames.size()) != cfg_.cameras)
    throw std::invalid_argument("encoder: got " + std::to_string(frames.size()) +
                                " cameras, configured for " + std::to_string(cfg_.cameras));
  if (n < 0) throw std::invalid_argument("encoder: negative frame count");
  for (size_t c = 0; c < frames.size(); ++c)
    if (n > 0 && !frames[c])
      throw std::invalid_argument("encoder: camera " + std::to_string(c) + " has no image data");
  const int P = cfg_.patch, cols = cfg_.width / P, per = patches_per_camera(), F = cfg_.features,
            To = tokens();
  const size_t frame_bytes = static_cast<size_t>(cfg_.height) * cfg_.width * 3;
  Eigen::MatrixXf out(static_cast<Eigen::Index>(To) * F, n);
  // One frame of one camera at a time: gather its patches (P*P*3, per), then two GEMMs.
  Eigen::MatrixXf patches(P * P * 3, per), hidden, feat;
  for (int f = 0; f < n; ++f)
    for (int c = 0; c < cfg_.cameras; ++c) {
      const uint8_t* img = frames[static_cast<size_t>(c)] + static_cast<size_t>(f) * frame_bytes;
      for (int k = 0; k < per; ++k) {
        const int r0 = (k / cols) * P, c0 = (k % cols) * P;
        int i = 0;
        for (int y = 0; y < P; ++y)
          for (int x = 0; x < P; ++x)
            for (int ch = 0; ch < 3; ++ch)
              patches(i++, k) =
                  static_cast<float>(
                      img[(static_cast<size_t>(r0 + y) * cfg_.width + (c0 + x)) * 3 + ch]) /
                      255.0f -
                  0.5f;
      }
      hidden.noalias() = w1_ * patches;
      hidden = (hidden.colwise() + b1_).cwiseMax(0.0f);
      feat.noalias() = w2_ * hidden;
      feat += pos_;
      feat.colwise() += cam_.col(c);
      out.col(f).segment(static_cast<Eigen::Index>(c) * per * F,
                         static_cast<Eigen::Index>(per) * F) =
          Eigen::Map<const Eigen::VectorXf>(feat.data(), feat.size());
    }
  return out;
}

}  // namespace tess::nn
