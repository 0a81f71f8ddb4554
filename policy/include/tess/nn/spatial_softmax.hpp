// Spatial soft-argmax (Levine et al. 2016; robomimic's SpatialSoftmax): each channel of a feature
// map becomes the expected image position of its softmax over the pixels, a keypoint that moves
// with what the channel detects, at sub-pixel precision.
// Shapes: A (K, B*H*W) one column per pixel, item-major then row-major; out (2K, B), the x of
// the K channels then their y, in [-1, 1] (x left to right, y top to bottom).
#pragma once
#include "tess/nn/params.hpp"

namespace tess::nn {

template <class S>
class SpatialSoftmax {
 public:
  SpatialSoftmax(int height, int width)
      : h_(height), w_(width), xs_(height * width), ys_(height * width) {
    for (int r = 0; r < h_; ++r)
      for (int c = 0; c < w_; ++c) {
        xs_[r * w_ + c] = w_ > 1 ? static_cast<S>(2.0 * c / (w_ - 1) - 1.0) : S(0);
        ys_[r * w_ + c] = h_ > 1 ? static_cast<S>(2.0 * r / (h_ - 1) - 1.0) : S(0);
      }
  }

  // Keeps the softmax weights (K, B*H*W) for backward.
  void forward(const Mat<S>& A, Mat<S>& out) {
    const int K = static_cast<int>(A.rows()), N = h_ * w_, B = static_cast<int>(A.cols()) / N;
    P_.resize(K, A.cols());
    out.resize(2 * K, B);
    for (int b = 0; b < B; ++b) {
      auto a = A.middleCols(static_cast<Eigen::Index>(b) * N, N);
      auto p = P_.middleCols(static_cast<Eigen::Index>(b) * N, N);
      p = (a.colwise() - a.rowwise().maxCoeff()).array().exp().matrix();
      p.array().colwise() /= p.rowwise().sum().array();
      out.col(b).head(K) = p * xs_;
      out.col(b).tail(K) = p * ys_;
    }
  }

  // The softmax weights of the last forward, (K, B*H*W).
  const Mat<S>& weights() const { return P_; }

  // dA += P .* (gx (x - x_mean) + gy (y - y_mean)), from the weights of the last forward and its
  // output `out`; dA must already have A's shape.
  void backward_add(const Mat<S>& out, const Mat<S>& dout, Mat<S>& dA) const {
    const int K = static_cast<int>(P_.rows()), N = h_ * w_, B = static_cast<int>(out.cols());
    Mat<S> d(K, N);
    for (int b = 0; b < B; ++b) {
      const Vec<S> gx = dout.col(b).head(K), gy = dout.col(b).tail(K);
      d = gx * xs_.transpose() + gy * ys_.transpose();
      d.colwise() -= gx.cwiseProduct(out.col(b).head(K)) + gy.cwiseProduct(out.col(b).tail(K));
      dA.middleCols(static_cast<Eigen::Index>(b) * N, N) +=
          d.cwiseProduct(P_.middleCols(static_cast<Eigen::Index>(b) * N, N));
    }
  }

 private:
  int h_, w_;
  Vec<S> xs_, ys_;  // (H*W) pixel coordinates
  Mat<S> P_;
};

}  // namespace tess::nn
