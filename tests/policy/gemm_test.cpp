// The float GEMM (oneDNN) against Eigen in double, for every operand form the layers use.
#include <gtest/gtest.h>

#include "tess/nn/gemm.hpp"
#include "test_util.hpp"

namespace tess::nn {
namespace {

using test::MatD;
using test::random_mat;

MatD op(const MatD& x, Op o) { return o == Op::N ? x : MatD(x.transpose()); }

// Relative Frobenius error of the float result against the double one.
double rel_error(const Mat<float>& got, const MatD& want) {
  return (got.cast<double>() - want).norm() / want.norm();
}

TEST(Gemm, MatchesEigenForEveryOperandForm) {
  Rng rng(31);
  const int m = 37, n = 53, k = 29;  // odd sizes, so edge kernels run too
  for (Op a : {Op::N, Op::T}) {
    for (Op b : {Op::N, Op::T}) {
      const MatD A = a == Op::N ? random_mat(rng, m, k) : random_mat(rng, k, m);
      const MatD B = b == Op::N ? random_mat(rng, k, n) : random_mat(rng, n, k);
      const MatD C0 = random_mat(rng, m, n);
      const Mat<float> Af = A.cast<float>(), Bf = B.cast<float>();
      Mat<float> C = C0.cast<float>();
      gemm(Af, a, Bf, b, C, false);
      EXPECT_LT(rel_error(C, op(A, a) * op(B, b)), 1e-6) << "overwrite, ops " << int(a) << int(b);
      C = C0.cast<float>();
      gemm(Af, a, Bf, b, C, true);
      EXPECT_LT(rel_error(C, C0 + op(A, a) * op(B, b)), 1e-6)
          << "accumulate, ops " << int(a) << int(b);
      // The double overload computes the same product in Eigen.
      MatD Cd = C0;
      gemm(A, a, B, b, Cd, true);
      EXPECT_LT((Cd - (C0 + op(A, a) * op(B, b))).norm(), 1e-12);
    }
  }
}

TEST(Gemm, ReadsAndWritesBlocksOfLargerMatrices) {
  Rng rng(32);
  const Mat<float> big_a = random_mat(rng, 40, 30).cast<float>(),
                   big_b = random_mat(rng, 25, 50).cast<float>();
  Mat<float> big_c = Mat<float>::Zero(60, 60);
  // A 10 x 20 block of A (leading dimension 40) times a 20 x 7 block of B into a 10 x 7 block of C.
  gemm(big_a.block(3, 5, 10, 20), Op::N, big_b.block(2, 9, 20, 7), Op::N, big_c.block(4, 6, 10, 7),
       false);
  const MatD want =
      big_a.block(3, 5, 10, 20).cast<double>() * big_b.block(2, 9, 20, 7).cast<double>();
  EXPECT_LT(rel_error(big_c.block(4, 6, 10, 7), want), 1e-6);
  big_c.block(4, 6, 10, 7).setZero();
  EXPECT_EQ(big_c.norm(), 0.0f) << "the product wrote outside its block";
}

TEST(Gemm, EmptyInnerDimensionClearsOrKeeps) {
  const Mat<float> A(3, 0), B(0, 4);
  Mat<float> C = Mat<float>::Constant(3, 4, 2.0f);
  gemm(A, Op::N, B, Op::N, C, true);
  EXPECT_EQ(C.sum(), 24.0f);
  gemm(A, Op::N, B, Op::N, C, false);
  EXPECT_EQ(C.norm(), 0.0f);
}

TEST(Gemm, RejectsShapesThatDoNotAgree) {
  const Mat<float> A = Mat<float>::Ones(3, 4), B = Mat<float>::Ones(5, 2);
  Mat<float> C(3, 2);
  try {
    gemm(A, Op::N, B, Op::N, C, false);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("(3 x 4) (5 x 2) into (3 x 2)"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace tess::nn
