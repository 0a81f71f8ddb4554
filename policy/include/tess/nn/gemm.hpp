// The linear layers' products: C = op(A) op(B), or C += op(A) op(B) with accumulate.
// Float, which training and sampling run in, goes to oneDNN's sgemm: on the network's shapes
// (128 to 512 features, 16 to 4096 tokens) it ran 1.3x to 1.8x faster than Eigen's GEMM on one
// core (docs/results/policy_bench.md). Double, which only the gradient checks use, stays in
// Eigen. The float GEMM runs on the calling thread: tessera threads over the batch instead
// (train.cpp).
#pragma once
#include "tess/nn/params.hpp"

namespace tess::nn {

enum class Op { N, T };  // use the operand as it is, or its transpose

void gemm(const Eigen::Ref<const Mat<float>>& A, Op a, const Eigen::Ref<const Mat<float>>& B, Op b,
          Eigen::Ref<Mat<float>> C, bool accumulate);

// The same product in Eigen: the double GEMM, and the baseline of tests/bench/policy/gemm_bench.
template <class S>
void eigen_gemm(const Eigen::Ref<const Mat<S>>& A, Op a, const Eigen::Ref<const Mat<S>>& B, Op b,
                Eigen::Ref<Mat<S>> C, bool accumulate) {
  auto product = [&](const auto& x, const auto& y) {
    if (accumulate)
      C.noalias() += x * y;
    else
      C.noalias() = x * y;
  };
  if (a == Op::T && b == Op::T)
    product(A.transpose(), B.transpose());
  else if (a == Op::T)
    product(A.transpose(), B);
  else if (b == Op::T)
    product(A, B.transpose());
  else
    product(A, B);
}

inline void gemm(const Eigen::Ref<const Mat<double>>& A, Op a,
                 const Eigen::Ref<const Mat<double>>& B, Op b, Eigen::Ref<Mat<double>> C,
                 bool accumulate) {
  eigen_gemm<double>(A, a, B, b, C, accumulate);
}

}  // namespace tess::nn
