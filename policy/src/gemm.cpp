#include "tess/nn/gemm.hpp"
#include <oneapi/dnnl/dnnl.h>
#include <stdexcept>
#include <string>
#ifdef _OPENMP
#include <omp.h>
#endif

namespace tess::nn {

void gemm(const Eigen::Ref<const Mat<float>>& A, Op a, const Eigen::Ref<const Mat<float>>& B, Op b,
          Eigen::Ref<Mat<float>> C, bool accumulate) {
  const Eigen::Index m = a == Op::N ? A.rows() : A.cols(), k = a == Op::N ? A.cols() : A.rows();
  const Eigen::Index n = b == Op::N ? B.cols() : B.rows(), kb = b == Op::N ? B.rows() : B.cols();
  if (k != kb || C.rows() != m || C.cols() != n)
    throw std::invalid_argument("gemm: shapes do not agree: (" + std::to_string(m) + " x " +
                                std::to_string(k) + ") (" + std::to_string(kb) + " x " +
                                std::to_string(n) + ") into (" + std::to_string(C.rows()) + " x " +
                                std::to_string(C.cols()) + ")");
  if (m == 0 || n == 0) return;
  if (k == 0) {
    if (!accumulate) C.setZero();
    return;
  }
#ifdef _OPENMP
  // oneDNN threads a GEMM over omp_get_max_threads() when it is called outside a parallel
  // region; this GEMM gets one (gemm.hpp).
  const int threads = omp_get_max_threads();
  if (threads != 1) omp_set_num_threads(1);
#endif
  // oneDNN is row-major; a column-major C = op(A) op(B) is the row-major C^T = op(B)^T op(A)^T.
  const dnnl_status_t status = dnnl_sgemm(
      b == Op::N ? 'N' : 'T', a == Op::N ? 'N' : 'T', n, m, k, 1.0f, B.data(), B.outerStride(),
      A.data(), A.outerStride(), accumulate ? 1.0f : 0.0f, C.data(), C.outerStride());
#ifdef _OPENMP
  if (threads != 1) omp_set_num_threads(threads);
#endif
  if (status != dnnl_success)
    throw std::runtime_error("gemm: oneDNN sgemm failed with status " + std::to_string(status));
}

}  // namespace tess::nn
