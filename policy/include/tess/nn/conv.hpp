// 3x3 stride-2 zero-padded convolution of feature maps, as an im2col and a Linear layer.
// Shapes: X (C, B*H*W) one column per pixel, item-major then row-major; Y (C', B*Ho*Wo) with
// Ho = (H+1)/2, Wo = (W+1)/2.
#pragma once
#include "tess/nn/linear.hpp"

namespace tess::nn {

template <class S>
class Conv3x3s2 {
 public:
  Conv3x3s2(Params<S>& p, const std::string& name, int in, int out, int height, int width)
      : lin_(p, name, 9 * in, out), c_(in), h_(height), w_(width) {}
  void init(Rng& rng) { lin_.init(rng); }
  int out_height() const { return (h_ + 1) / 2; }
  int out_width() const { return (w_ + 1) / 2; }

  void forward(const Mat<S>& X, Mat<S>& Y) {
    const Eigen::Index B = X.cols() / (static_cast<Eigen::Index>(h_) * w_);
    cols_.setZero(9 * c_, B * out_height() * out_width());
    each_tap(B, [&](Eigen::Index in, Eigen::Index out, int tap) {
      cols_.col(out).segment(tap * c_, c_) = X.col(in);
    });
    lin_.forward(cols_, Y);
  }
  // Parameter gradients, and dX (resized) when it is not null.
  void backward(const Mat<S>& dY, Mat<S>* dX) {
    const Eigen::Index B = dY.cols() / (static_cast<Eigen::Index>(out_height()) * out_width());
    if (!dX) {
      lin_.backward(cols_, dY, nullptr);
      return;
    }
    Mat<S> dcols;
    lin_.backward(cols_, dY, &dcols, true);
    dX->setZero(c_, B * h_ * w_);
    each_tap(B, [&](Eigen::Index in, Eigen::Index out, int tap) {
      dX->col(in) += dcols.col(out).segment(tap * c_, c_);
    });
  }

 private:
  // f(input pixel column, output pixel column, tap 0..8) for every tap that lands inside.
  template <class F>
  void each_tap(Eigen::Index B, F&& f) const {
    const int ho = out_height(), wo = out_width();
    for (Eigen::Index b = 0; b < B; ++b)
      for (int r = 0; r < ho; ++r)
        for (int c = 0; c < wo; ++c)
          for (int tap = 0; tap < 9; ++tap) {
            const int y = 2 * r + tap / 3 - 1, x = 2 * c + tap % 3 - 1;
            if (y < 0 || y >= h_ || x < 0 || x >= w_) continue;
            f((b * h_ + y) * w_ + x, (b * ho + r) * wo + c, tap);
          }
  }
  Linear<S> lin_;
  int c_, h_, w_;
  Mat<S> cols_;
};

}  // namespace tess::nn
