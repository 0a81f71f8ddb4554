// Fully connected layer, forward and backward side by side.
// Shapes: X (in, N) one column per token, W (out, in), b (out), Y (out, N).
#pragma once
#include "tess/nn/gemm.hpp"
#include "tess/nn/params.hpp"
#include "tess/nn/rng.hpp"

namespace tess::nn {

template <class S>
class Linear {
 public:
  Linear() = default;
  Linear(Params<S>& p, const std::string& name, int in, int out, bool bias = true)
      : p_(&p),
        in_(in),
        out_(out),
        bias_(bias),
        w_(p.add(name + ".weight", out, in, true)),
        b_(bias ? p.add(name + ".bias", out, 1, false) : 0) {}

  // Uniform in +-1/sqrt(in), as PyTorch initialises nn.Linear; biases start at zero.
  void init(Rng& rng, double scale = 1.0) {
    const double a = scale / std::sqrt(static_cast<double>(in_));
    auto W = p_->w(w_);
    for (Eigen::Index i = 0; i < W.size(); ++i)
      W.data()[i] = static_cast<S>(a * (2.0 * rng.uniform() - 1.0));
    if (bias_) p_->w(b_).setZero();
  }

  // Y = W X + b. The bias is written first and the product added to it, one pass over Y fewer
  // than adding the bias afterwards.
  void forward(const Mat<S>& X, Mat<S>& Y) const {
    Y.resize(out_, X.cols());
    if (bias_) Y.colwise() = p_->w(b_).col(0);
    gemm(p_->w(w_), Op::N, X, Op::N, Y, bias_);
  }

  // Y += W X + b: the residual form, with no temporary for the layer's output.
  void forward_add(const Mat<S>& X, Mat<S>& Y) const {
    if (bias_) Y.colwise() += p_->w(b_).col(0);
    gemm(p_->w(w_), Op::N, X, Op::N, Y, true);
  }

  // dW += dY X^T, db += sum_n dY, dX += W^T dY (dX may be null when the input is data).
  // With overwrite, dX = W^T dY instead: saves zeroing a buffer that only this layer feeds.
  void backward(const Mat<S>& X, const Mat<S>& dY, Mat<S>* dX, bool overwrite = false) const {
    gemm(dY, Op::N, X, Op::T, p_->g(w_), true);
    if (bias_) p_->g(b_).col(0) += dY.rowwise().sum();
    if (!dX) return;
    if (overwrite) dX->resize(in_, dY.cols());
    gemm(p_->w(w_), Op::T, dY, Op::N, *dX, !overwrite);
  }

  int in() const { return in_; }
  int out() const { return out_; }

 private:
  Params<S>* p_ = nullptr;
  int in_ = 0, out_ = 0;
  bool bias_ = true;
  size_t w_ = 0, b_ = 0;
};

}  // namespace tess::nn
