// instruction_reliance: nn::instruction_reliance of trained state or pose-encoder policies on a
// dataset, stage start by stage start: how many times their loss there grows when they are told
// another training tuple, or another level of one slot. A policy that reads its instruction
// where only it decides shows large multiples; one that blends the candidates shows multiples
// near 1 (reliance.hpp).
// Usage: instruction_reliance [--start-steps N] DATASET.hdf5 POLICY.tpol...
#include <cstdio>
#include <exception>
#include <string>

#include "tess/data/dataset.hpp"
#include "tess/experiment/policy_file.hpp"
#include "tess/experiment/training.hpp"
#include "tess/nn/reliance.hpp"

int main(int argc, char** argv) {
  using namespace tess;
  int start_steps = 16;
  if (argc > 2 && std::string(argv[1]) == "--start-steps") {
    start_steps = std::stoi(argv[2]);
    argv += 2;
    argc -= 2;
  }
  if (argc < 3) {
    std::fprintf(stderr,
                 "usage: instruction_reliance [--start-steps N] DATASET.hdf5 POLICY.tpol...\n");
    return 2;
  }
  try {
    const data::Dataset d = data::Dataset::open(argv[1]);
    experiment::TrainingDataCache cache;
    for (int i = 2; i < argc; ++i) {
      const experiment::TrainedPolicy trained = experiment::load_trained_policy(argv[i]);
      const nn::Policy& p = *trained.policy;
      const nn::Dataset& data = cache.get(d, trained)->data;
      std::printf("%s\n  stage start  demos  windows  loss    x loss told another: tuple", argv[i]);
      for (size_t s = 0; s < trained.vocab.size(); ++s) std::printf("  slot %zu", s + 1);
      std::printf("\n");
      for (const nn::StageReliance& r : nn::instruction_reliance(p, data, start_steps)) {
        std::printf("  %-11d  %-5d  %-7ld  %.4f  %25.2f", r.stage + 1, r.demos, r.windows, r.loss,
                    r.other_tuple);
        for (double x : r.other_level) std::printf(" %7.2f", x);
        std::printf("\n");
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "instruction_reliance: %s\n", e.what());
    return 1;
  }
  return 0;
}
