// The float GEMM of the policy's linear layers (oneDNN, tess::nn::gemm) against Eigen's own
// product, on the network's shapes, and the GEMM peak that run.sh divides by.
// Prints:  shape <name> <m> <n> <k> <eigen GFLOP/s> <oneDNN GFLOP/s>
//          peak <threads> <GFLOP/s>   (threads independent 1024^3 products, one per thread, as
//                                      tessera runs one batch shard per thread)
// Usage: gemm_bench [threads for the peak, default 1]
#include <omp.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <vector>

#include "tess/nn/gemm.hpp"

namespace {

using tess::nn::Op;
using Matf = Eigen::MatrixXf;

double seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Best of 5 timings of `reps` calls, in GFLOP/s.
double rate(double flops, const std::function<void()>& call) {
  const int reps = std::max(3, static_cast<int>(4e8 / flops));
  double best = 1e30;
  for (int round = 0; round < 5; ++round) {
    const double t0 = seconds();
    for (int i = 0; i < reps; ++i) call();
    best = std::min(best, (seconds() - t0) / reps);
  }
  return flops / best / 1e9;
}

struct Shape {
  const char* name;
  int m, n, k;
  Op a, b;
};

void shape(const Shape& s) {
  const Matf A = s.a == Op::N ? Matf::Random(s.m, s.k) : Matf::Random(s.k, s.m);
  const Matf B = s.b == Op::N ? Matf::Random(s.k, s.n) : Matf::Random(s.n, s.k);
  Matf C = Matf::Zero(s.m, s.n);
  const double flops = 2.0 * s.m * s.n * s.k;
  const double eigen = rate(flops, [&] { tess::nn::eigen_gemm<float>(A, s.a, B, s.b, C, true); });
  const double onednn = rate(flops, [&] { tess::nn::gemm(A, s.a, B, s.b, C, true); });
  std::printf("shape %s %d %d %d %.1f %.1f\n", s.name, s.m, s.n, s.k, eigen, onednn);
}

}  // namespace

int main(int argc, char** argv) {
  const int threads = argc > 1 ? std::atoi(argv[1]) : 1;
  Eigen::setNbThreads(1);
  // N = 512 columns: a training micro-batch of 32 samples x 16 action tokens; N = 16: one chunk.
  for (int n : {512, 16}) {
    shape({"W*X", 128, n, 128, Op::N, Op::N});
    shape({"W*X(mlp.up)", 512, n, 128, Op::N, Op::N});
    shape({"W*X(mlp.down)", 128, n, 512, Op::N, Op::N});
    shape({"W^T*dY", 128, n, 128, Op::T, Op::N});
    if (n > 16) shape({"dY*X^T", 128, 128, n, Op::N, Op::T});
  }
  const int d = 1024;
  std::vector<Matf> a(threads, Matf::Random(d, d)), b(threads, Matf::Random(d, d)),
      c(threads, Matf::Zero(d, d));
  const double peak = rate(2.0 * d * d * d * threads, [&] {
#pragma omp parallel for num_threads(threads)
    for (int t = 0; t < threads; ++t) tess::nn::gemm(a[t], Op::N, b[t], Op::N, c[t], false);
  });
  std::printf("peak %d %.1f\n", threads, peak);
}
