// The pretrained keypoint encoder (see pose_encoder.hpp for why it exists and how it is built).
#include "tess/nn/pose_encoder.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "tess/nn/optimizer.hpp"

namespace tess::nn {

void PoseEncoderConfig::validate() const {
  auto positive = [](long v, const char* name) {
    if (v <= 0)
      throw std::invalid_argument(std::string("pose encoder config: ") + name +
                                  " must be positive, got " + std::to_string(v));
  };
  positive(height, "height");
  positive(width, "width");
  positive(cameras, "cameras");
  positive(channels, "channels");
  positive(features, "features");
  positive(hidden, "hidden");
  positive(targets, "targets");
  positive(steps, "steps");
  positive(batch, "batch");
  if (!(lr > 0) || !std::isfinite(lr))
    throw std::invalid_argument("pose encoder config: lr must be positive and finite");
}

template <class S>
void im2col_3x3_stride2(const uint8_t* image, int height, int width, Mat<S>& X,
                        Eigen::Index first) {
  const int ho = (height + 1) / 2, wo = (width + 1) / 2;
  for (int r = 0; r < ho; ++r)
    for (int c = 0; c < wo; ++c) {
      S* col = X.col(first + r * wo + c).data();
      for (int dy = 0; dy < 3; ++dy)
        for (int dx = 0; dx < 3; ++dx) {
          const int y = 2 * r + dy - 1, x = 2 * c + dx - 1;
          const bool inside = y >= 0 && y < height && x >= 0 && x < width;
          for (int ch = 0; ch < 3; ++ch)
            *col++ = inside ? static_cast<S>(image[(static_cast<size_t>(y) * width + x) * 3 + ch]) /
                                      S(255) -
                                  S(0.5)
                            : S(0);
        }
    }
}

std::array<double, 2> keypoint_pixel(const PoseEncoderConfig& cfg, double kx, double ky) {
  const double c = (kx + 1) / 2 * (cfg.middle_width() - 1),
               r = (ky + 1) / 2 * (cfg.middle_height() - 1);
  return {4 * c + 0.5, 4 * r + 0.5};
}

KeypointTarget keypoint_target(const PoseEncoderConfig& cfg, double x, double y) {
  KeypointTarget t;
  if (!(x >= 0 && x < cfg.width && y >= 0 && y < cfg.height)) return t;
  const int h2 = cfg.middle_height(), w2 = cfg.middle_width();
  const double r = std::clamp((y - 0.5) / 4, 0.0, h2 - 1.0),
               c = std::clamp((x - 0.5) / 4, 0.0, w2 - 1.0);
  const int r0 = static_cast<int>(r), c0 = static_cast<int>(c);
  const int r1 = std::min(r0 + 1, h2 - 1), c1 = std::min(c0 + 1, w2 - 1);
  const float fy = static_cast<float>(r - r0), fx = static_cast<float>(c - c0);
  t.cell = {r0 * w2 + c0, r0 * w2 + c1, r1 * w2 + c0, r1 * w2 + c1};
  t.weight = {(1 - fy) * (1 - fx), (1 - fy) * fx, fy * (1 - fx), fy * fx};
  return t;
}

template <class S>
PoseNet<S>::PoseNet(Params<S>& p, const PoseEncoderConfig& cfg)
    : cfg_(cfg),
      fc1_(p, "pose.fc1", cfg.cameras * cfg.per_camera(), cfg.hidden),
      fc2_(p, "pose.fc2", cfg.hidden, cfg.targets) {
  cfg.validate();
  const int h1 = cfg.out_height(), w1 = cfg.out_width(), h2 = cfg.middle_height(),
            w2 = cfg.middle_width();
  for (int c = 0; c < cfg.cameras; ++c) {
    const std::string name = "pose.camera" + std::to_string(c);
    cams_.push_back({Linear<S>(p, name + ".conv1", 27, cfg.channels),
                     Conv3x3s2<S>(p, name + ".conv2", cfg.channels, cfg.features, h1, w1),
                     Conv3x3s2<S>(p, name + ".conv3", cfg.features, cfg.features, h2, w2),
                     SpatialSoftmax<S>(h2, w2),
                     {},
                     {},
                     {},
                     {}});
  }
}

template <class S>
void PoseNet<S>::init(Rng& rng) {
  for (Camera& c : cams_) {
    c.conv1.init(rng);
    c.conv2.init(rng);
    c.conv3.init(rng);
  }
  fc1_.init(rng);
  fc2_.init(rng);
}

template <class S>
void PoseNet<S>::forward(const std::vector<Mat<S>>& cols, Mat<S>& out) {
  if (static_cast<int>(cols.size()) != cfg_.cameras)
    throw std::invalid_argument("pose encoder: got " + std::to_string(cols.size()) +
                                " cameras, configured for " + std::to_string(cfg_.cameras));
  cols_ = &cols;
  key_targets_ = nullptr;
  const Eigen::Index B = cols[0].cols() /
                         (static_cast<Eigen::Index>(cfg_.out_height()) * cfg_.out_width()),
                     F = cfg_.flat(), Z = cfg_.per_camera();
  z_.resize(static_cast<Eigen::Index>(cfg_.cameras) * Z, B);
  for (int c = 0; c < cfg_.cameras; ++c) {
    Camera& cam = cams_[static_cast<size_t>(c)];
    cam.conv1.forward(cols[static_cast<size_t>(c)], cam.a1);
    cam.a1 = cam.a1.cwiseMax(S(0));
    cam.conv2.forward(cam.a1, cam.a2);
    cam.a2 = cam.a2.cwiseMax(S(0));
    cam.conv3.forward(cam.a2, cam.a3);
    cam.a3 = cam.a3.cwiseMax(S(0));
    cam.keypoints.forward(cam.a2, cam.points);
    // An item's pixel columns are contiguous, so its flattened map is one column of F numbers.
    z_.middleRows(static_cast<Eigen::Index>(c) * Z, F) =
        Eigen::Map<const Mat<S>>(cam.a3.data(), F, B);
    z_.middleRows(static_cast<Eigen::Index>(c) * Z + F, Z - F) = cam.points;
  }
  fc1_.forward(z_, h_);
  h_ = h_.cwiseMax(S(0));
  fc2_.forward(h_, out);
}

template <class S>
double PoseNet<S>::keypoint_loss(const KeypointTarget* t, int channels, S weight) {
  if (channels < 0 || channels > cfg_.features)
    throw std::invalid_argument("pose encoder: " + std::to_string(channels) +
                                " supervised keypoints, the middle map has " +
                                std::to_string(cfg_.features) + " channels");
  const int N = cfg_.middle_height() * cfg_.middle_width();
  double loss = 0;
  long visible = 0;
  for (int c = 0; c < cfg_.cameras; ++c) {
    const Mat<S>& P = cams_[static_cast<size_t>(c)].keypoints.weights();
    const Eigen::Index B = P.cols() / N;
    for (Eigen::Index b = 0; b < B; ++b)
      for (int e = 0; e < channels; ++e) {
        const KeypointTarget& k = t[(b * cfg_.cameras + c) * channels + e];
        if (!k.visible()) continue;
        ++visible;
        for (int j = 0; j < 4; ++j)
          if (k.weight[static_cast<size_t>(j)] > 0)
            loss -= k.weight[static_cast<size_t>(j)] *
                    std::log(std::max(
                        static_cast<double>(P(e, b * N + k.cell[static_cast<size_t>(j)])), 1e-30));
      }
  }
  key_targets_ = visible > 0 ? t : nullptr;
  key_channels_ = channels;
  key_scale_ = visible > 0 ? weight / static_cast<S>(visible) : S(0);
  return visible > 0 ? static_cast<double>(weight) * loss / static_cast<double>(visible) : 0.0;
}

template <class S>
void PoseNet<S>::backward(const Mat<S>& dout) {
  // A ReLU's gradient from its output: zero where the output is.
  auto relu_back = [](const Mat<S>& y, Mat<S>& d) {
    d = d.cwiseProduct((y.array() > S(0)).template cast<S>().matrix());
  };
  const Eigen::Index F = cfg_.flat(), Z = cfg_.per_camera(), B = dout.cols();
  Mat<S> dh, dz, d3, d2, d1;
  fc2_.backward(h_, dout, &dh, true);
  relu_back(h_, dh);
  fc1_.backward(z_, dh, &dz, true);
  for (int c = 0; c < cfg_.cameras; ++c) {
    Camera& cam = cams_[static_cast<size_t>(c)];
    d3 = dz.middleRows(static_cast<Eigen::Index>(c) * Z, F);
    d3.resize(cfg_.features, F / cfg_.features * B);  // back to one column per pixel
    relu_back(cam.a3, d3);
    cam.conv3.backward(d3, &d2);
    cam.keypoints.backward_add(cam.points,
                               dz.middleRows(static_cast<Eigen::Index>(c) * Z + F, Z - F), d2);
    if (key_targets_) add_keypoint_gradient(c, d2);
    relu_back(cam.a2, d2);
    cam.conv2.backward(d2, &d1);
    relu_back(cam.a1, d1);
    cam.conv1.backward((*cols_)[static_cast<size_t>(c)], d1, nullptr);
  }
}

// The cross-entropy's gradient with respect to the softmax's inputs: scale * (P - target).
template <class S>
void PoseNet<S>::add_keypoint_gradient(int c, Mat<S>& d2) const {
  const Mat<S>& P = cams_[static_cast<size_t>(c)].keypoints.weights();
  const int N = cfg_.middle_height() * cfg_.middle_width();
  const Eigen::Index B = P.cols() / N;
  for (Eigen::Index b = 0; b < B; ++b)
    for (int e = 0; e < key_channels_; ++e) {
      const KeypointTarget& k = key_targets_[(b * cfg_.cameras + c) * key_channels_ + e];
      if (!k.visible()) continue;
      d2.row(e).segment(b * N, N) += key_scale_ * P.row(e).segment(b * N, N);
      for (int j = 0; j < 4; ++j)
        d2(e, b * N + k.cell[static_cast<size_t>(j)]) -=
            key_scale_ * S(k.weight[static_cast<size_t>(j)]);
    }
}

template class PoseNet<float>;
template class PoseNet<double>;
template void im2col_3x3_stride2<float>(const uint8_t*, int, int, Mat<float>&, Eigen::Index);
template void im2col_3x3_stride2<double>(const uint8_t*, int, int, Mat<double>&, Eigen::Index);

std::vector<Mat<float>> camera_inputs(const PoseEncoderConfig& cfg,
                                      const std::vector<CameraFrame>& frames,
                                      const std::vector<size_t>& which) {
  const Eigen::Index pixels = static_cast<Eigen::Index>(cfg.out_height()) * cfg.out_width();
  std::vector<Mat<float>> cols(static_cast<size_t>(cfg.cameras),
                               Mat<float>(27, pixels * static_cast<Eigen::Index>(which.size())));
  for (size_t c = 0; c < cols.size(); ++c)
    for (size_t j = 0; j < which.size(); ++j)
      im2col_3x3_stride2(frames[which[j]][c], cfg.height, cfg.width, cols[c],
                         static_cast<Eigen::Index>(j) * pixels);
  return cols;
}

PoseEncoder::PoseEncoder(const PoseEncoderConfig& cfg) : cfg_(cfg), net_(params_, cfg) {
  params_.allocate();
  Rng rng(cfg.seed);
  net_.init(rng);
  targets.mean = Eigen::VectorXf::Zero(cfg.targets);
  targets.scale = Eigen::VectorXf::Ones(cfg.targets);
}

PoseEncoder::PoseEncoder(const PoseEncoder& other) : PoseEncoder(other.cfg_) {
  params_.value = other.params_.value;
  targets = other.targets;
}

Eigen::MatrixXf PoseEncoder::encode(const std::vector<const uint8_t*>& frames, int n,
                                    Eigen::MatrixXf* keypoints) const {
  if (static_cast<int>(frames.size()) != cfg_.cameras)
    throw std::invalid_argument("pose encoder: got " + std::to_string(frames.size()) +
                                " cameras, configured for " + std::to_string(cfg_.cameras));
  if (n < 0) throw std::invalid_argument("pose encoder: negative frame count");
  for (size_t c = 0; c < frames.size(); ++c)
    if (n > 0 && !frames[c])
      throw std::invalid_argument("pose encoder: camera " + std::to_string(c) +
                                  " has no image data");
  const size_t frame_bytes = static_cast<size_t>(cfg_.height) * cfg_.width * 3;
  Eigen::MatrixXf out(cfg_.targets, n), part;
  const Eigen::Index K = 2 * cfg_.features;
  if (keypoints) keypoints->resize(cfg_.cameras * K, n);
  constexpr int kChunk = 64;  // frames per forward pass, to bound the activations' memory
  for (int f0 = 0; f0 < n; f0 += kChunk) {
    const int m = std::min(kChunk, n - f0);
    std::vector<CameraFrame> chunk(static_cast<size_t>(m));
    std::vector<size_t> which(static_cast<size_t>(m));
    for (int j = 0; j < m; ++j) {
      which[static_cast<size_t>(j)] = static_cast<size_t>(j);
      for (size_t c = 0; c < frames.size(); ++c)
        chunk[static_cast<size_t>(j)].push_back(frames[c] +
                                                static_cast<size_t>(f0 + j) * frame_bytes);
    }
    net_.forward(camera_inputs(cfg_, chunk, which), part);
    targets.invert(part);
    out.middleCols(f0, m) = part;
    for (int c = 0; keypoints && c < cfg_.cameras; ++c)
      keypoints->block(c * K, f0, K, m) = net_.keypoints(c);
  }
  return out;
}

PoseFit train_pose_encoder(PoseEncoder& enc, const std::vector<CameraFrame>& frames,
                           const Eigen::MatrixXf& targets, const std::vector<char>& heldout,
                           const std::function<void(int)>& progress,
                           const KeypointSupervision* keypoints,
                           const std::vector<double>& draw_weights) {
  const PoseEncoderConfig& cfg = enc.config();
  const size_t per_frame = keypoints ? static_cast<size_t>(cfg.cameras * keypoints->channels) : 0;
  if (keypoints && keypoints->targets.size() != frames.size() * per_frame)
    throw std::invalid_argument(
        "pose encoder training: " + std::to_string(keypoints->targets.size()) +
        " keypoint targets for " + std::to_string(frames.size()) + " frames of " +
        std::to_string(cfg.cameras) + " cameras and " + std::to_string(keypoints->channels) +
        " keypoints");
  if (targets.rows() != cfg.targets || targets.cols() != static_cast<Eigen::Index>(frames.size()) ||
      heldout.size() != frames.size())
    throw std::invalid_argument("pose encoder training: " + std::to_string(frames.size()) +
                                " frames, " + std::to_string(targets.cols()) +
                                " target columns of " + std::to_string(targets.rows()) +
                                " (configured for " + std::to_string(cfg.targets) + "), " +
                                std::to_string(heldout.size()) + " held-out flags");
  if (!targets.allFinite()) throw std::invalid_argument("pose encoder training: non-finite target");
  if (!draw_weights.empty() && draw_weights.size() != frames.size())
    throw std::invalid_argument("pose encoder training: " + std::to_string(draw_weights.size()) +
                                " draw weights for " + std::to_string(frames.size()) + " frames");
  std::vector<size_t> train, test;
  for (size_t i = 0; i < frames.size(); ++i) (heldout[i] ? test : train).push_back(i);
  if (train.empty()) throw std::invalid_argument("pose encoder training: no training frames");
  // The training frames' cumulative draw weights, for drawing by inverse transform.
  std::vector<double> cumulative;
  for (size_t i = 0; i < train.size() && !draw_weights.empty(); ++i) {
    const double w = draw_weights[train[i]];
    if (!(w >= 0) || !std::isfinite(w))
      throw std::invalid_argument("pose encoder training: draw weight " + std::to_string(w) +
                                  " of frame " + std::to_string(train[i]) +
                                  " is not finite and non-negative");
    cumulative.push_back((i == 0 ? 0.0 : cumulative.back()) + w);
  }
  if (!draw_weights.empty() && !(cumulative.back() > 0))
    throw std::invalid_argument("pose encoder training: every training frame has draw weight 0");
  // The unweighted draw is the one every cached encoder was trained with.
  const auto draw = [&](Rng& rng) {
    if (draw_weights.empty()) return train[rng.below_modulo(train.size())];
    const double u = rng.uniform() * cumulative.back();
    const size_t j = static_cast<size_t>(std::upper_bound(cumulative.begin(), cumulative.end(), u) -
                                         cumulative.begin());
    return train[std::min(j, train.size() - 1)];
  };

  // Target statistics from the training frames; constant targets keep a unit scale.
  Eigen::MatrixXd t(cfg.targets, static_cast<Eigen::Index>(train.size()));
  for (size_t j = 0; j < train.size(); ++j)
    t.col(static_cast<Eigen::Index>(j)) =
        targets.col(static_cast<Eigen::Index>(train[j])).cast<double>();
  const Eigen::VectorXd mean = t.rowwise().mean();
  const Eigen::VectorXd sd = ((t.colwise() - mean).array().square().rowwise().mean()).sqrt();
  enc.targets.mean = mean.cast<float>();
  enc.targets.scale = (sd.array() > 1e-6).select(sd, 1.0).cast<float>();

  Params<float>& p = enc.params();
  PoseNet<float>& net = enc.net();
  const std::vector<char> all(p.entries().size(), 1);
  AdamWState opt;
  AdamWOptions o;
  Rng rng(cfg.seed ^ 0x706f7365ull);  // "pose": the data order, apart from the initial weights
  PoseFit fit;
  Mat<float> pred, want(cfg.targets, cfg.batch);
  std::vector<size_t> batch(static_cast<size_t>(cfg.batch));
  std::vector<KeypointTarget> batch_keypoints(static_cast<size_t>(cfg.batch) * per_frame);
  for (int step = 0; step < cfg.steps; ++step) {
    for (int j = 0; j < cfg.batch; ++j) {
      const size_t i = draw(rng);
      batch[static_cast<size_t>(j)] = i;
      want.col(j) = targets.col(static_cast<Eigen::Index>(i));
      if (keypoints)
        std::copy_n(keypoints->targets.begin() + static_cast<std::ptrdiff_t>(i * per_frame),
                    per_frame,
                    batch_keypoints.begin() +
                        static_cast<std::ptrdiff_t>(static_cast<size_t>(j) * per_frame));
    }
    enc.targets.apply(want);
    const std::vector<Mat<float>> cols = camera_inputs(cfg, frames, batch);
    net.forward(cols, pred);
    const Mat<float> diff = pred - want;
    const double loss = diff.squaredNorm() / static_cast<double>(diff.size());
    if (!std::isfinite(loss))
      throw std::runtime_error("pose encoder training: non-finite loss at step " +
                               std::to_string(step));
    fit.losses.push_back(static_cast<float>(loss));
    if (keypoints) {
      const double ce =
          net.keypoint_loss(batch_keypoints.data(), keypoints->channels, keypoints->weight);
      if (!std::isfinite(ce))
        throw std::runtime_error("pose encoder training: non-finite keypoint loss at step " +
                                 std::to_string(step));
      fit.keypoint_losses.push_back(static_cast<float>(ce));
    }
    p.grad.setZero();
    net.backward(diff * (2.0f / static_cast<float>(diff.size())));
    const double norm = grad_norm(p, all);
    adamw_step(p, opt, o, all, schedule_lr(step, cfg.steps, cfg.steps / 20, cfg.lr, cfg.lr * 0.01),
               norm > 1.0 ? 1.0 / norm : 1.0);
    if (progress) progress(step + 1);
  }

  fit.heldout_rms = Eigen::VectorXf::Zero(cfg.targets);
  if (!test.empty()) {
    Eigen::VectorXd sq = Eigen::VectorXd::Zero(cfg.targets);
    for (size_t i : test)
      sq += (enc.encode(frames[i], 1).col(0) - targets.col(static_cast<Eigen::Index>(i)))
                .cast<double>()
                .array()
                .square()
                .matrix();
    fit.heldout_rms = (sq / static_cast<double>(test.size())).array().sqrt().cast<float>();
  }
  return fit;
}

}  // namespace tess::nn
