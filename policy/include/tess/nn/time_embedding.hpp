// Flow time t in [0, 1] -> a width-C vector: fixed sinusoids, then a learned GELU MLP.
// Shapes: t (B), F (C, B) sinusoid features, Y (C, B).
#pragma once
#include <cmath>

#include "tess/nn/mlp.hpp"

namespace tess::nn {

// Half sines, half cosines of t * 1000 at geometric frequencies (as in DDPM / DiT), so that the
// small time differences of 10 Euler steps are well resolved.
template <class S>
void sinusoid_features(const Vec<S>& t, int C, Mat<S>& F) {
  const int half = C / 2;
  F.setZero(C, t.size());
  for (Eigen::Index b = 0; b < t.size(); ++b)
    for (int i = 0; i < half; ++i) {
      const S freq = std::exp(-std::log(S(10000)) * static_cast<S>(i) / static_cast<S>(half));
      const S a = S(1000) * t[b] * freq;
      F(i, b) = std::sin(a);
      F(half + i, b) = std::cos(a);
    }
}

template <class S>
class TimeEmbedding {
 public:
  TimeEmbedding() = default;
  TimeEmbedding(Params<S>& p, const std::string& name, int C)
      : C_(C), mlp_(p, name + ".mlp", C, C, C) {}

  void init(Rng& rng) { mlp_.init(rng); }

  void forward(const Vec<S>& t, Mat<S>& Y) {
    sinusoid_features(t, C_, F_);
    mlp_.forward(F_, Y);
  }

  // The time is an input, not a parameter: only the MLP gets gradients.
  void backward(const Mat<S>& dY) {
    dF_.setZero(F_.rows(), F_.cols());
    mlp_.backward(F_, dY, dF_);
  }

 private:
  int C_ = 0;
  Mlp<S> mlp_;
  Mat<S> F_, dF_;
};

}  // namespace tess::nn
