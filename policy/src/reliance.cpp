// instruction_reliance (reliance.hpp): losses of the stage-start windows under other
// instructions.
#include "tess/nn/reliance.hpp"

#include <map>
#include <set>

#include "tess/base/rng.hpp"
#include "tess/nn/batch.hpp"
#include "tess/nn/train.hpp"

namespace tess::nn {

namespace {

constexpr size_t kBatch = 256;

// The stage each window starts: the last of its demo's stage starts at or before it.
std::map<int, std::vector<Window>> windows_by_stage(const Dataset& data, int start_steps) {
  std::map<int, std::vector<Window>> out;
  for (const Window& w : stage_start_windows(data, start_steps)) {
    const std::vector<int> starts = stage_starts(data.demos[static_cast<size_t>(w.demo)]);
    int stage = 0;
    while (stage + 1 < static_cast<int>(starts.size()) &&
           starts[static_cast<size_t>(stage) + 1] <= w.start)
      ++stage;
    out[stage].push_back(w);
  }
  return out;
}

// The summed loss of `windows` when told each of `told` in turn, with the flow noise and time
// of `seed`: each batch is built once and read under every instruction.
std::vector<double> summed_losses(const Policy& p, Model<float>& model, const Dataset& data,
                                  const std::vector<Window>& windows,
                                  const std::vector<std::vector<int>>& told, uint64_t seed) {
  BatchBuilder builder(p.config, p.norm);
  Rng rng(seed);
  std::vector<double> sums(told.size(), 0.0);
  for (size_t from = 0; from < windows.size(); from += kBatch) {
    const auto first = windows.begin() + static_cast<std::ptrdiff_t>(from);
    const std::vector<Window> picked(
        first, first + static_cast<std::ptrdiff_t>(std::min(kBatch, windows.size() - from)));
    FlowBatch<float>& fb = builder.build(data, picked, rng, TimeSampling::Uniform);
    for (size_t i = 0; i < told.size(); ++i) {
      for (size_t b = 0; b < picked.size(); ++b)
        std::copy(told[i].begin(), told[i].end(),
                  fb.cond.instruction.begin() + static_cast<std::ptrdiff_t>(b * told[i].size()));
      sums[i] += static_cast<double>(model.loss(fb)) * static_cast<double>(picked.size());
    }
  }
  return sums;
}

// At most `n` of `windows`, evenly spaced, in their order.
std::vector<Window> evenly_spaced(const std::vector<Window>& windows, size_t n) {
  if (windows.size() <= n) return windows;
  std::vector<Window> out;
  for (size_t i = 0; i < n; ++i) out.push_back(windows[i * windows.size() / n]);
  return out;
}

}  // namespace

std::vector<StageReliance> instruction_reliance(const Policy& p, const Dataset& data,
                                                int start_steps, uint64_t seed,
                                                RelianceLimits limits) {
  validate(data, p.config);
  Model<float> model(p.config);  // the weights it acts with; loss() keeps its activations here
  model.params().value = p.ema.size() > 0 ? p.ema : p.model->params().value;
  std::set<std::vector<int>> tuples;
  for (const Demo& d : data.demos) tuples.insert(d.instruction);
  const size_t slots = static_cast<size_t>(p.config.slots());
  std::vector<StageReliance> out;
  Rng draw(seed);
  for (const auto& [stage, all_windows] : windows_by_stage(data, start_steps)) {
    const std::vector<Window> windows = evenly_spaced(all_windows, limits.max_windows);
    std::map<std::vector<int>, std::vector<Window>> by_instruction;
    for (const Window& w : windows)
      by_instruction[data.demos[static_cast<size_t>(w.demo)].instruction].push_back(w);
    std::set<int> demos;
    for (const Window& w : windows) demos.insert(w.demo);
    double told = 0, other_tuple = 0;
    std::vector<double> other_level(slots, 0.0);
    for (const auto& [instruction, ws] : by_instruction) {
      // As trained, then each other tuple (or a sample of them), then each slot's other levels,
      // slot by slot.
      std::vector<std::vector<int>> others;
      for (const std::vector<int>& u : tuples)
        if (u != instruction) others.push_back(u);
      if (others.size() > limits.max_other_tuples) {
        draw.shuffle(others);
        others.resize(limits.max_other_tuples);
      }
      std::vector<std::vector<int>> told_as{instruction};
      told_as.insert(told_as.end(), others.begin(), others.end());
      for (size_t s = 0; s < slots; ++s)
        for (int shift = 1; shift < p.config.levels[s]; ++shift) {
          told_as.push_back(instruction);
          told_as.back()[s] = (instruction[s] + shift) % p.config.levels[s];
        }
      const std::vector<double> sums = summed_losses(p, model, data, ws, told_as, seed);
      size_t i = 0;
      told += sums[i++];
      for (; i <= others.size(); ++i) other_tuple += sums[i] / static_cast<double>(others.size());
      for (size_t s = 0; s < slots; ++s)
        for (int shift = 1; shift < p.config.levels[s]; ++shift)
          other_level[s] += sums[i++] / (p.config.levels[s] - 1);
    }
    StageReliance r;
    r.stage = stage;
    r.demos = static_cast<int>(demos.size());
    r.windows = static_cast<long>(windows.size());
    r.loss = told / static_cast<double>(windows.size());
    r.other_tuple = other_tuple / told;
    for (double x : other_level) r.other_level.push_back(x / told);
    out.push_back(std::move(r));
  }
  return out;
}

}  // namespace tess::nn
