// Turns raw observations and demo windows into the normalised inputs of the network.
#pragma once
#include <vector>

#include "tess/nn/model.hpp"
#include "tess/nn/normalize.hpp"
#include "tess/nn/rng.hpp"

namespace tess::nn {

enum class TimeSampling;

// c from raw per-item columns: obs (To*F, B), proprio (P, B), instruction (B*Sl).
void make_condition(const PolicyConfig& cfg, const Normalization& norm, const Eigen::MatrixXf& obs,
                    const Eigen::MatrixXf& proprio, const std::vector<int>& instruction,
                    Condition<float>& c);

// Assembles training batches, reusing its buffers from step to step.
class BatchBuilder {
 public:
  BatchBuilder(const PolicyConfig& cfg, const Normalization& norm) : cfg_(cfg), norm_(norm) {}
  // The windows' observations, proprio, instructions and padded action chunks, plus flow noise
  // (standard normal) and flow time, both drawn from rng. `obs`, when given, replaces the
  // windows' observations (one raw column per window, as Demo::obs holds them).
  FlowBatch<float>& build(const Dataset& data, const std::vector<Window>& picked, Rng& rng,
                          TimeSampling time, const Eigen::MatrixXf* obs = nullptr);

 private:
  const PolicyConfig& cfg_;
  const Normalization& norm_;
  Eigen::MatrixXf obs_, proprio_;
  std::vector<int> instruction_;
  FlowBatch<float> fb_;
};

// Flow time for one sample: uniform, or Beta(1.5, 1) by inverting its CDF t^1.5.
float sample_time(Rng& rng, TimeSampling time);

}  // namespace tess::nn
