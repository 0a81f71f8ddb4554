// Two-layer perceptron with a GELU between: the feed-forward part of every transformer block.
// Shapes: X (in, N), H and A (hidden, N), Y (out, N).
#pragma once
#include "tess/nn/gelu.hpp"
#include "tess/nn/linear.hpp"

namespace tess::nn {

template <class S>
class Mlp {
 public:
  Mlp() = default;
  Mlp(Params<S>& p, const std::string& name, int in, int hidden, int out)
      : fc1_(p, name + ".fc1", in, hidden), fc2_(p, name + ".fc2", hidden, out) {}

  void init(Rng& rng) {
    fc1_.init(rng);
    fc2_.init(rng);
  }

  void forward(const Mat<S>& X, Mat<S>& Y) {
    hidden(X);
    fc2_.forward(A_, Y);
  }

  // Y += the same: the residual form used by the transformer blocks.
  void forward_add(const Mat<S>& X, Mat<S>& Y) {
    hidden(X);
    fc2_.forward_add(A_, Y);
  }

  // dX += dL/dX (with overwrite, dX = dL/dX); X must be the input given to the last forward.
  void backward(const Mat<S>& X, const Mat<S>& dY, Mat<S>& dX, bool overwrite = false) {
    fc2_.backward(A_, dY, &dA_, true);
    gelu_backward(H_, dA_, dH_);
    fc1_.backward(X, dH_, &dX, overwrite);
  }

 private:
  // H = fc1 X, A = GELU(H): the hidden layer, kept for backward.
  void hidden(const Mat<S>& X) {
    fc1_.forward(X, H_);
    gelu_forward(H_, A_);
  }

  Linear<S> fc1_, fc2_;
  Mat<S> H_, A_, dA_, dH_;
};

}  // namespace tess::nn
