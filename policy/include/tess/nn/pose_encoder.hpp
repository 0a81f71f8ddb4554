// The pretrained vision encoder of obs: "rgb": camera images -> an estimate of every entity's
// state token, which the policy then reads as a state policy reads the simulator's poses.
//
// The paper freezes a pretrained DINOv2; its weights cannot be downloaded here, and a random
// frozen patch encoder (encoder.hpp) does not locate the objects well enough to grasp them. So
// tessera pretrains its own on its rendered frames, supervised by the poses the simulator
// recorded beside them, and freezes it before the policy trains. Per camera: three 3x3 stride-2
// convolutions with ReLU (84 -> 42 -> 21 -> 11 pixels); the last map flattened, and a keypoint
// per channel of the middle one (spatial soft-argmax, robomimic's keypoint encoder), from both
// cameras, go through a two-layer MLP to the targets. The flattened map says roughly where each
// feature is and trains quickly; the keypoints say it to a fraction of a pixel, but learn slowly
// alone (a flat softmax over 441 pixels barely moves for an object a few pixels wide). About
// 10 M multiply-adds a frame.
#pragma once
#include <cstdint>
#include <functional>
#include <vector>

#include "tess/nn/linear.hpp"
#include "tess/nn/normalize.hpp"
#include "tess/nn/conv.hpp"
#include "tess/nn/spatial_softmax.hpp"

namespace tess::nn {

struct PoseEncoderConfig {
  int height = 84, width = 84;  // camera size
  int cameras = 2;              // agentview and eye-in-hand
  int channels = 16;            // of the first 3x3 stride-2 convolution
  int features = 32;            // of the second and third
  int hidden = 256;             // of the MLP head
  int targets = 0;              // numbers estimated per frame: the policy's obs tokens * obs dim
  int steps = 4000;             // pretraining steps
  int batch = 32;               // frames per step
  double lr = 1e-3;
  uint64_t seed = 0;
  void validate() const;  // throws std::invalid_argument naming the bad field
  int out_height() const { return (height + 1) / 2; }  // of the first convolution
  int out_width() const { return (width + 1) / 2; }
  // Per camera: the flattened last map, then the middle map's keypoints (x then y).
  int flat() const { return features * ((out_height() + 3) / 4) * ((out_width() + 3) / 4); }
  int per_camera() const { return flat() + 2 * features; }
  bool operator==(const PoseEncoderConfig&) const = default;
};

// Frame `image` (height x width x 3 uint8 RGB, row-major) as the 3x3 stride-2 zero-padded
// convolution's input: 27 rows, out_height*out_width columns from column `first` of X.
template <class S>
void im2col_3x3_stride2(const uint8_t* image, int height, int width, Mat<S>& X, Eigen::Index first);

// The network with its parameters; S = double for the gradient checks.
template <class S>
class PoseNet {
 public:
  PoseNet(Params<S>& p, const PoseEncoderConfig& cfg);
  void init(Rng& rng);
  // cols[c]: camera c's im2col (27, B*out_height*out_width). Returns (targets, B), normalised.
  void forward(const std::vector<Mat<S>>& cols, Mat<S>& out);
  // Accumulates the parameter gradients of sum(out .* dout) from the last forward.
  void backward(const Mat<S>& dout);

 private:
  struct Camera {
    Linear<S> conv1;
    Conv3x3s2<S> conv2, conv3;
    SpatialSoftmax<S> keypoints;  // of a2
    Mat<S> a1, a2, a3, points;    // post-ReLU maps (channels, B*pixels); (2 * features, B)
  };
  PoseEncoderConfig cfg_;
  std::vector<Camera> cams_;
  Linear<S> fc1_, fc2_;
  const std::vector<Mat<S>>* cols_ = nullptr;
  Mat<S> z_, h_;  // (cams*per_camera, B) (hidden, B), post-ReLU
};

class PoseEncoder {
 public:
  explicit PoseEncoder(const PoseEncoderConfig& cfg);  // weights drawn from cfg.seed
  PoseEncoder(const PoseEncoder& other);
  PoseEncoder& operator=(const PoseEncoder&) = delete;

  const PoseEncoderConfig& config() const { return cfg_; }
  Params<float>& params() { return params_; }
  const Params<float>& params() const { return params_; }
  PoseNet<float>& net() { return net_; }
  Normalizer targets;  // statistics of the training targets; encode() returns raw units

  // frames[c] points at n consecutive images of camera c. Returns (targets, n), one column per
  // frame, in the units of the training targets. Not thread-safe (it reuses the activations):
  // each thread encodes with its own copy.
  Eigen::MatrixXf encode(const std::vector<const uint8_t*>& frames, int n) const;

 private:
  PoseEncoderConfig cfg_;
  Params<float> params_;
  mutable PoseNet<float> net_;
};

// One training frame: a pointer per camera.
using CameraFrame = std::vector<const uint8_t*>;

struct PoseFit {
  std::vector<float> losses;     // mean squared error of the normalised targets, per step
  Eigen::VectorXf heldout_rms;   // (targets) rms error on the held-out frames, raw units
};

// Pretrains `enc` on frames[i] -> targets.col(i); frames with heldout[i] set are only measured.
// Sets enc.targets from the training frames. `progress(step)` is called after every step.
PoseFit train_pose_encoder(PoseEncoder& enc, const std::vector<CameraFrame>& frames, const Eigen::MatrixXf& targets,
                           const std::vector<char>& heldout, const std::function<void(int)>& progress = {});

}  // namespace tess::nn
