// Layer normalisation over the feature dimension of each token, with gain and bias.
// Shapes: X (C, N), Y (C, N), gain (C), bias (C); caches xhat (C, N) and rstd (N).
#pragma once
#include <cmath>

#include "tess/nn/params.hpp"

namespace tess::nn {

template <class S>
class LayerNorm {
 public:
  LayerNorm() = default;
  LayerNorm(Params<S>& p, const std::string& name, int C)
      : p_(&p),
        C_(C),
        g_(p.add(name + ".weight", C, 1, false)),
        b_(p.add(name + ".bias", C, 1, false)) {}

  void init() {
    p_->w(g_).setOnes();
    p_->w(b_).setZero();
  }

  // y = (x - mean) / sqrt(var + eps) * gain + bias, var the biased variance as in PyTorch.
  // One token (column) at a time, so each is read once while it sits in L1.
  void forward(const Mat<S>& X, Mat<S>& Y) {
    const auto gain = p_->w(g_).col(0);
    const auto bias = p_->w(b_).col(0);
    const Eigen::Index N = X.cols();
    xhat_.resize(C_, N);
    rstd_.resize(N);
    Y.resize(C_, N);
    for (Eigen::Index j = 0; j < N; ++j) {
      auto xhat = xhat_.col(j);
      xhat = X.col(j).array() - X.col(j).mean();
      rstd_[j] = S(1) / std::sqrt(xhat.squaredNorm() / static_cast<S>(C_) + eps_);
      xhat *= rstd_[j];
      Y.col(j) = xhat.cwiseProduct(gain) + bias;
    }
  }

  // dx = rstd * (dxhat - mean(dxhat) - xhat * mean(dxhat * xhat)), dxhat = dy * gain; dX += dx.
  void backward(const Mat<S>& dY, Mat<S>& dX) {
    const auto gain = p_->w(g_).col(0);
    auto dgain = p_->g(g_).col(0);
    auto dbias = p_->g(b_).col(0);
    const S inv_c = S(1) / static_cast<S>(C_);
    for (Eigen::Index j = 0; j < dY.cols(); ++j) {
      const auto dy = dY.col(j);
      const auto xhat = xhat_.col(j);
      dgain += dy.cwiseProduct(xhat);
      dbias += dy;
      dxhat_ = dy.cwiseProduct(gain);
      const S m1 = dxhat_.sum() * inv_c, m2 = dxhat_.dot(xhat) * inv_c;
      dX.col(j).array() += ((dxhat_.array() - m1) - xhat.array() * m2) * rstd_[j];
    }
  }

 private:
  Params<S>* p_ = nullptr;
  int C_ = 0;
  size_t g_ = 0, b_ = 0;
  S eps_ = S(1e-5);
  Mat<S> xhat_;
  Vec<S> rstd_;
  Vec<S> dxhat_;  // (C) one token's dL/dxhat
};

}  // namespace tess::nn
