// Sampling an action chunk: integrate the learned velocity field from noise (t = 0) to t = 1.
#pragma once
#include <vector>

#include "tess/nn/policy.hpp"
#include "tess/nn/rng.hpp"

namespace tess::nn {

struct SampleOptions {
  int steps = 10;       // integration steps
  bool heun = false;    // Heun's second-order method instead of Euler (two evaluations a step)
  bool use_ema = true;  // sample with the EMA weights when the policy has them
  int threads = 1;      // batch items are split across this many model replicas (B >= threads)
  // Instruction guidance, w: classifier-free guidance with no null instruction to train. The
  // velocity v is pushed away from its mean over each slot's levels (the others kept):
  //   v + (w - 1) * sum over slots s of (v - mean over levels l of v[slot s told l]),
  // meant to make a policy that only loosely tells its instruction's targets apart follow them;
  // on Q1's policies every w above 1 lowered ID success, as it extrapolates past the target
  // (docs/results/seed_sweep.md). 1 is the plain policy; w costs 1 + sum_s (levels_s - 1)
  // evaluations a step.
  double guidance = 1;
};

// Integrates x (A, B*Hc) in place from noise at t = 0 to t = 1 with m's velocity field for c.
void integrate_flow(Model<float>& m, const Condition<float>& c, Eigen::MatrixXf& x,
                    const SampleOptions& opts);

// One chunk per batch item. obs (To*F, B), proprio (P, B) raw; instruction (B*Sl) levels.
// Returns (A, B*Hc) actions in the data's units, clipped to [-1, 1]; item b's chunk is columns
// b*Hc .. b*Hc+Hc-1, to be executed in order (the caller runs the first 8 and re-plans).
Eigen::MatrixXf sample_chunk(Policy& policy, const Eigen::MatrixXf& obs,
                             const Eigen::MatrixXf& proprio, const std::vector<int>& instruction,
                             Rng& rng, const SampleOptions& opts = {});

}  // namespace tess::nn
