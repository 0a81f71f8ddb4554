// instruction_reliance: nn::instruction_reliance of trained state or pose-encoder policies on a
// dataset, stage start by stage start: how many times their loss there grows when they are told
// another training tuple, or another level of one slot. A policy that reads its instruction
// where only it decides shows large multiples; one that blends the candidates shows multiples
// near 1 (reliance.hpp).
// Usage: instruction_reliance [--start-steps N] DATASET.hdf5 POLICY.tpol...
//        instruction_reliance [--start-steps N] --snapshots-of POLICY.tpol DATASET.hdf5 SNAPSHOT...
// The second form reads training checkpoints (copies of a training's "<policy>.partial" taken
// while it ran) as that finished policy's earlier states: how reliance grew over training.
#include <cstdio>
#include <exception>
#include <memory>
#include <string>

#include "tess/data/dataset.hpp"
#include "tess/experiment/policy_file.hpp"
#include "tess/experiment/training.hpp"
#include "tess/nn/checkpoint.hpp"
#include "tess/nn/reliance.hpp"

namespace {

void print_reliance(const tess::experiment::TrainedPolicy& trained, const tess::nn::Dataset& data,
                    int start_steps) {
  std::printf("  stage start  demos  windows  loss    x loss told another: tuple");
  for (size_t s = 0; s < trained.vocab.size(); ++s) std::printf("  slot %zu", s + 1);
  std::printf("\n");
  for (const tess::nn::StageReliance& r :
       tess::nn::instruction_reliance(*trained.policy, data, start_steps)) {
    std::printf("  %-11d  %-5d  %-7ld  %.4f  %25.2f", r.stage + 1, r.demos, r.windows, r.loss,
                r.other_tuple);
    for (double x : r.other_level) std::printf(" %7.2f", x);
    std::printf("\n");
  }
}

}  // namespace

int main(int argc, char** argv) {
  using namespace tess;
  int start_steps = 16;
  std::string snapshots_of;
  while (argc > 2 &&
         (std::string(argv[1]) == "--start-steps" || std::string(argv[1]) == "--snapshots-of")) {
    if (std::string(argv[1]) == "--start-steps")
      start_steps = std::stoi(argv[2]);
    else
      snapshots_of = argv[2];
    argv += 2;
    argc -= 2;
  }
  if (argc < 3) {
    std::fprintf(stderr,
                 "usage: instruction_reliance [--start-steps N] DATASET.hdf5 POLICY.tpol...\n"
                 "       instruction_reliance [--start-steps N] --snapshots-of POLICY.tpol "
                 "DATASET.hdf5 SNAPSHOT...\n");
    return 2;
  }
  try {
    const data::Dataset d = data::Dataset::open(argv[1]);
    experiment::TrainingDataCache cache;
    if (!snapshots_of.empty()) {
      experiment::TrainedPolicy trained = experiment::load_trained_policy(snapshots_of);
      const nn::Dataset& data = cache.get(d, trained)->data;
      for (int i = 2; i < argc; ++i) {
        nn::TrainingCheckpoint snapshot = nn::load_training(argv[i]);
        std::printf("%s: step %lld of %lld\n", argv[i], static_cast<long long>(snapshot.state.step),
                    static_cast<long long>(snapshot.state.steps));
        trained.policy = std::make_shared<const nn::Policy>(std::move(snapshot.policy));
        print_reliance(trained, data, start_steps);
      }
      return 0;
    }
    for (int i = 2; i < argc; ++i) {
      const experiment::TrainedPolicy trained = experiment::load_trained_policy(argv[i]);
      std::printf("%s\n", argv[i]);
      print_reliance(trained, cache.get(d, trained)->data, start_steps);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "instruction_reliance: %s\n", e.what());
    return 1;
  }
  return 0;
}
