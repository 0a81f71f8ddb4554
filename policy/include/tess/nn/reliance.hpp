// How much a trained policy's predictions depend on its instruction where only the instruction
// can decide: the first steps of each stage of its training demos (stage_starts). A policy that
// reads its instruction there is far off when told another target; one that follows the motion
// and blends the candidates barely changes, and its ID success is low. The training loss, which
// is mostly the other windows, does not tell the two apart.
#pragma once
#include <vector>

#include "tess/nn/data.hpp"
#include "tess/nn/policy.hpp"

namespace tess::nn {

struct StageReliance {
  int stage = 0;     // the stage the windows start (0 the first)
  int demos = 0;     // demos with that stage start (fewer than all: a regrasp, not a task stage)
  long windows = 0;  // windows in the first start_steps steps of that stage, over those demos
  double loss = 0;   // their flow-matching loss, as trained
  // The same loss, with the same flow noise and time, as a multiple of `loss`, when the
  // instruction is another of the dataset's instructions (each in turn, averaged; 0 when it has
  // only one), and when one slot names each of its other levels (per slot). On a design whose
  // slots always change together (a diagonal) a policy may read any one slot, so a single slot's
  // multiple can be near 1 in a policy that works: `other_tuple` is the one that tells.
  double other_tuple = 0;
  std::vector<double> other_level;
};

// Per stage start present in `data`, in stage order, with the weights the policy acts with (its
// EMA when it has one); the flow noise and time come from `seed`. A slot of one level gets 0.
// The cost grows with the windows times the tuples, so a large set is measured on a sample: each
// instruction is told at most `max_other_tuples` of the others (drawn with `seed`), and a stage
// reads at most `max_windows` of its windows (evenly spaced). The defaults leave every set up to
// 16 tuples and 2048 demos whole.
struct RelianceLimits {
  size_t max_other_tuples = 15;
  size_t max_windows = 32768;
};
std::vector<StageReliance> instruction_reliance(const Policy& policy, const Dataset& data,
                                                int start_steps = 16, uint64_t seed = 7,
                                                RelianceLimits limits = {});

}  // namespace tess::nn
