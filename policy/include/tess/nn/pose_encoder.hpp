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
// alone (a flat softmax over 441 pixels barely moves for an object a few pixels wide) unless
// they are supervised: where the frames are labelled with each entity's projection into the
// cameras, channel e's softmax is trained by a cross-entropy to peak on entity e. About 10 M
// multiply-adds a frame.
#pragma once
#include <array>
#include <cstdint>
#include <functional>
#include <vector>

#include "tess/nn/conv.hpp"
#include "tess/nn/linear.hpp"
#include "tess/nn/normalize.hpp"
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
  int middle_height() const { return (out_height() + 1) / 2; }  // of the second, whose keypoints
  int middle_width() const { return (out_width() + 1) / 2; }    // are read and supervised
  // Per camera: the flattened last map, then the middle map's keypoints (x then y).
  int flat() const { return features * ((out_height() + 3) / 4) * ((out_width() + 3) / 4); }
  int per_camera() const { return flat() + 2 * features; }
  bool operator==(const PoseEncoderConfig&) const = default;
};

// Where one supervised channel of a camera's middle map should put its softmax: up to four cells
// (row-major in the map) whose weights sum to 1, bilinear around an entity's projection, so that
// the channel's keypoint is the projection itself; no cells when the entity is out of view.
struct KeypointTarget {
  std::array<int32_t, 4> cell{-1, -1, -1, -1};
  std::array<float, 4> weight{};
  bool visible() const { return cell[0] >= 0; }
};

// The target of a point at image position (x, y) in pixels (sim::project's convention): the
// middle map's cell (r, c) is centred on input pixel (4r, 4c) after two stride-2 convolutions.
KeypointTarget keypoint_target(const PoseEncoderConfig& cfg, double x, double y);
// The image position, in pixels, of a middle-map keypoint (kx, ky) in [-1, 1]: the inverse of
// the mapping keypoint_target trains the keypoints towards.
std::array<double, 2> keypoint_pixel(const PoseEncoderConfig& cfg, double kx, double ky);

// Direct supervision of the keypoints: channel e of every camera's middle map learns, by a
// cross-entropy on its softmax, to peak where entity e is in that camera's frame.
struct KeypointSupervision {
  int channels = 0;                     // entities supervised, channels 0 .. channels-1
  float weight = 0.1f;                  // of the mean cross-entropy beside the regression's error
  std::vector<KeypointTarget> targets;  // per frame, then camera, then entity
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
  // After forward: the supervised channels' mean cross-entropy against `t` (B * cameras *
  // channels entries, per item, camera, entity) over the visible ones, times `weight`; the next
  // backward adds its gradient.
  double keypoint_loss(const KeypointTarget* t, int channels, S weight);
  // Accumulates the parameter gradients of sum(out .* dout) from the last forward, plus the
  // keypoint loss's when it was computed after that forward.
  void backward(const Mat<S>& dout);
  // After forward: camera c's keypoints of every channel of its middle map, (2 * features, B),
  // the x of the channels then their y, in [-1, 1].
  const Mat<S>& keypoints(int camera) const { return cams_[static_cast<size_t>(camera)].points; }

 private:
  struct Camera {
    Linear<S> conv1;
    Conv3x3s2<S> conv2, conv3;
    SpatialSoftmax<S> keypoints;  // of a2
    Mat<S> a1, a2, a3, points;    // post-ReLU maps (channels, B*pixels); (2 * features, B)
  };
  void add_keypoint_gradient(int camera, Mat<S>& d2) const;

  PoseEncoderConfig cfg_;
  std::vector<Camera> cams_;
  Linear<S> fc1_, fc2_;
  const std::vector<Mat<S>>* cols_ = nullptr;
  const KeypointTarget* key_targets_ = nullptr;  // of keypoint_loss, until the next forward
  int key_channels_ = 0;
  S key_scale_ = 0;  // weight / visible targets
  Mat<S> z_, h_;     // (cams*per_camera, B) (hidden, B), post-ReLU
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
  // frame, in the units of the training targets. `keypoints`, when given, receives every camera's
  // keypoints, (cameras * 2 * features, n) in PoseNet::keypoints' layout, camera after camera.
  // Not thread-safe (it reuses the activations): each thread encodes with its own copy.
  Eigen::MatrixXf encode(const std::vector<const uint8_t*>& frames, int n,
                         Eigen::MatrixXf* keypoints = nullptr) const;

 private:
  PoseEncoderConfig cfg_;
  Params<float> params_;
  mutable PoseNet<float> net_;
};

// One training frame: a pointer per camera.
using CameraFrame = std::vector<const uint8_t*>;

// The network's input for frames[which[j]]: per camera, their im2col side by side.
std::vector<Mat<float>> camera_inputs(const PoseEncoderConfig& cfg,
                                      const std::vector<CameraFrame>& frames,
                                      const std::vector<size_t>& which);

struct PoseFit {
  std::vector<float> losses;           // mean squared error of the normalised targets, per step
  std::vector<float> keypoint_losses;  // the supervised keypoints' cross-entropy, per step
  Eigen::VectorXf heldout_rms;         // (targets) rms error on the held-out frames, raw units
};

// Pretrains `enc` on frames[i] -> targets.col(i); frames with heldout[i] set are only measured.
// Sets enc.targets from the training frames. `keypoints`, when given, adds its cross-entropy to
// the loss. `draw_weights`, when not empty, draws training frame i into a batch in proportion to
// draw_weights[i] (which weights its loss by as much); empty draws every frame alike.
// `progress(step)` is called after every step.
PoseFit train_pose_encoder(PoseEncoder& enc, const std::vector<CameraFrame>& frames,
                           const Eigen::MatrixXf& targets, const std::vector<char>& heldout,
                           const std::function<void(int)>& progress = {},
                           const KeypointSupervision* keypoints = nullptr,
                           const std::vector<double>& draw_weights = {});

}  // namespace tess::nn
