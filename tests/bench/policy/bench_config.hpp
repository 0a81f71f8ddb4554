// The network the benchmark times (tessera and the PyTorch reference build the same one), and
// its multiply-accumulate count per sample, from which GFLOP/s and the GEMM peak fraction follow.
#pragma once
#include "tess/nn/config.hpp"

namespace tess::nn::bench {

// The reference head (16 action tokens, width 128, 4 blocks, 5 context tokens = 4
// instruction tokens + proprio) behind a 2-layer Q-Former over 12 state tokens.
inline PolicyConfig bench_config() {
  PolicyConfig c;
  c.obs_tokens = 12;
  c.obs_dim = 8;
  c.levels = {4, 4, 4, 4};
  c.width = 128;
  c.heads = 4;
  c.qformer_layers = 2;
  c.head_layers = 4;
  c.mlp_ratio = 4;
  return c;
}

// Multiply-accumulates of one block: self-attention over T tokens, cross to Tk, MLP.
inline double block_macs(double T, double Tk, double C, double hidden) {
  const double self = 4 * T * C * C + 2 * T * T * C;
  const double cross = 2 * T * C * C + 2 * Tk * C * C + 2 * T * Tk * C;
  return self + cross + 2 * T * C * hidden;
}

inline double condition_macs(const PolicyConfig& c) {
  const double C = c.width, Sl = c.slots(), To = c.obs_tokens;
  return To * c.obs_dim * C + c.qformer_layers * block_macs(Sl, To, C, C * c.mlp_ratio) +
         c.proprio_dim * C;
}

inline double velocity_macs(const PolicyConfig& c) {
  const double C = c.width, Hc = c.chunk;
  return 2 * Hc * c.action_dim * C + 2 * C * C +
         c.head_layers * block_macs(Hc, c.slots() + 1, C, C * c.mlp_ratio);
}

// FLOPs of one training sample: forward (2 per MAC) plus backward (twice the forward).
inline double train_flops(const PolicyConfig& c) {
  return 3 * 2 * (condition_macs(c) + velocity_macs(c));
}
// FLOPs of one sampled chunk: the conditioning once, the velocity `steps` times.
inline double chunk_flops(const PolicyConfig& c, int steps) {
  return 2 * (condition_macs(c) + steps * velocity_macs(c));
}

}  // namespace tess::nn::bench
