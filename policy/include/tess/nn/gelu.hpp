// GELU with the tanh approximation (PyTorch's approximate="tanh"), elementwise.
#pragma once
#include "tess/nn/params.hpp"

namespace tess::nn {

template <class S>
void gelu_forward(const Mat<S>& X, Mat<S>& Y) {
  const S k = S(0.7978845608028654);  // sqrt(2 / pi)
  Y.resize(X.rows(), X.cols());
  Y.array() =
      S(0.5) * X.array() * (S(1) + (k * (X.array() + S(0.044715) * X.array().cube())).tanh());
}

// dX = dY * gelu'(X)
template <class S>
void gelu_backward(const Mat<S>& X, const Mat<S>& dY, Mat<S>& dX) {
  const S k = S(0.7978845608028654);
  const auto x = X.array();
  const auto th = (k * (x + S(0.044715) * x.cube())).tanh();
  const auto dth = (S(1) - th.square()) * k * (S(1) + S(3 * 0.044715) * x.square());
  dX.resize(X.rows(), X.cols());
  dX.array() = dY.array() * (S(0.5) * (S(1) + th) + S(0.5) * x * dth);
}

}  // namespace tess::nn
