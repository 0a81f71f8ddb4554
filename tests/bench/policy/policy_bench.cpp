// Times tessera's policy: training samples/s at batch 64 and 256, and the latency of one
// sampled 16-step chunk (10 Euler steps) at batch 1 and 64, on the given thread count.
// Usage: policy_bench <threads>. Prints one line per figure:
//   <train|chunk> <batch> <threads> <wall value> <GFLOP/s> <CPU-time value>
// values in samples/s (train) or ms (chunk); the CPU-time value (process CPU seconds) is the
// figure that survives other processes sharing the cores.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <vector>

#include "bench_config.hpp"
#include "tess/nn/sampler.hpp"
#include "tess/nn/train.hpp"

namespace {

using namespace tess::nn;
using Clock = std::chrono::steady_clock;

Dataset synthetic_data(const PolicyConfig& c, int demos, int T) {
  Rng rng(1);
  Dataset data;
  for (int d = 0; d < demos; ++d) {
    Demo demo;
    demo.obs.resize(c.obs_tokens * c.obs_dim, T);
    demo.proprio.resize(c.proprio_dim, T);
    demo.actions.resize(c.action_dim, T);
    for (Eigen::Index i = 0; i < demo.obs.size(); ++i)
      demo.obs.data()[i] = static_cast<float>(rng.normal());
    for (Eigen::Index i = 0; i < demo.proprio.size(); ++i)
      demo.proprio.data()[i] = static_cast<float>(rng.normal());
    for (Eigen::Index i = 0; i < demo.actions.size(); ++i)
      demo.actions.data()[i] = static_cast<float>(2 * rng.uniform() - 1);
    for (int s = 0; s < c.slots(); ++s)
      demo.instruction.push_back(static_cast<int>(rng.below_modulo(c.levels[s])));
    data.demos.push_back(std::move(demo));
  }
  return data;
}

double cpu_seconds() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

struct Timing {
  double wall = 0, cpu = 0;  // the figure by wall-clock time and by process CPU time
};

// Samples per second (wall, CPU) over `steps` training steps after 3 untimed ones.
Timing train_rate(const Dataset& data, const PolicyConfig& c, int batch, int steps, int threads) {
  TrainOptions o;
  o.steps = steps + 3;
  o.batch = batch;
  o.threads = threads;
  o.progress_every = 1;
  Clock::time_point start;
  double cpu_start = 0;
  o.progress = [&](const TrainProgress& p) {
    if (p.step == 3) {
      start = Clock::now();
      cpu_start = cpu_seconds();
    }
  };
  train_policy(data, c, o);
  const double wall = std::chrono::duration<double>(Clock::now() - start).count(),
               cpu = cpu_seconds() - cpu_start;
  return {batch * steps / wall, batch * steps / cpu};
}

// Median milliseconds (wall, CPU) of one chunk for a batch of `batch` observations.
Timing chunk_ms(Policy& p, const Dataset& data, int batch, int reps, int threads) {
  const PolicyConfig& c = p.config;
  Eigen::MatrixXf obs(c.obs_tokens * c.obs_dim, batch), proprio(c.proprio_dim, batch);
  std::vector<int> instr;
  for (int b = 0; b < batch; ++b) {
    const Demo& d = data.demos[static_cast<size_t>(b) % data.demos.size()];
    obs.col(b) = d.obs.col(0);
    proprio.col(b) = d.proprio.col(0);
    instr.insert(instr.end(), d.instruction.begin(), d.instruction.end());
  }
  Rng rng(2);
  std::vector<double> ms, cpu;
  for (int r = 0; r < reps + 1; ++r) {
    const auto t0 = Clock::now();
    const double c0 = cpu_seconds();
    SampleOptions so;
    so.threads = threads;
    const Eigen::MatrixXf chunk = sample_chunk(p, obs, proprio, instr, rng, so);
    if (r >= 1) {
      ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
      cpu.push_back(1e3 * (cpu_seconds() - c0));
    }
    if (!chunk.allFinite()) std::abort();
  }
  std::sort(ms.begin(), ms.end());
  std::sort(cpu.begin(), cpu.end());
  return {ms[ms.size() / 2], cpu[cpu.size() / 2]};
}

}  // namespace

int main(int argc, char** argv) {
  const int threads = argc > 1 ? std::atoi(argv[1]) : 1;
  const PolicyConfig c = bench::bench_config();
  const Dataset data = synthetic_data(c, 16, 40);
  std::printf("# tessera policy: %s, %zu parameters, %.1f MFLOP per training sample\n",
              c.describe().c_str(), Model<float>(c).params().size(), bench::train_flops(c) / 1e6);
  for (int batch : {64, 256}) {
    const Timing rate = train_rate(data, c, batch, batch == 64 ? 32 : 8, threads);
    std::printf("train %d %d %.1f %.1f %.1f\n", batch, threads, rate.wall,
                rate.wall * bench::train_flops(c) / 1e9, rate.cpu);
    std::fflush(stdout);
  }
  TrainOptions o;
  o.steps = 1;
  o.batch = 8;
  o.threads = threads;
  Policy p = train_policy(data, c, o);
  for (int batch : {1, 64}) {
    const Timing ms = chunk_ms(p, data, batch, batch == 1 ? 30 : 3, threads);
    std::printf("chunk %d %d %.3f %.1f %.3f\n", batch, threads, ms.wall,
                batch * bench::chunk_flops(c, 10) / (ms.wall * 1e6), ms.cpu);
    std::fflush(stdout);
  }
  return 0;
}
