// Loss and gradient of one batch split across threads: each thread runs a whole replica of the
// network on its share, and the gradients are summed in a fixed order. One synchronisation per
// step instead of one per GEMM keeps two threads useful when another process shares the cores,
// and the fixed split keeps results bitwise reproducible for a given thread count.
// Each thread passes its share through the network in micro-batches of at most kMicroBatch
// items, accumulating the gradient: the activations of a larger pass outgrow the caches and
// cost more per sample. In tests/bench/policy, batch 256 on 2 threads trained 1143 samples/s
// in one pass per thread and 1590 in micro-batches of 32 (batch 64: 1557).
#pragma once
#include <memory>
#include <vector>

#include "tess/nn/model.hpp"

namespace tess::nn {

class ShardedGradient {
 public:
  static constexpr int kMicroBatch = 32;

  ShardedGradient(Model<float>& main, int threads);

  // Sets main.params().grad to the gradient of the batch's mean loss and returns that loss;
  // with `dobs`, also the loss's gradient with respect to batch.cond.obs, (F, B*To).
  float compute(const FlowBatch<float>& batch, Mat<float>* dobs = nullptr);

 private:
  // Loss of items [b0, b1) as a share of the whole batch of B; adds its gradient to m's, and
  // writes the items' columns of dobs when given.
  float accumulate(Model<float>& m, const FlowBatch<float>& batch, int b0, int b1,
                   FlowBatch<float>& scratch, Mat<float>* dobs) const;

  Model<float>& main_;
  std::vector<std::unique_ptr<Model<float>>> replicas_;  // threads - 1, for shards 1..
  std::vector<FlowBatch<float>> shards_;                 // per thread, the current micro-batch
};

// Items [b0, b0 + n) of a conditioning, and of a batch, for a model with config c.
void slice_condition(const Condition<float>& cond, const PolicyConfig& c, int b0, int n,
                     Condition<float>& out);
void slice_batch(const FlowBatch<float>& batch, const PolicyConfig& c, int b0, int n,
                 FlowBatch<float>& out);

}  // namespace tess::nn
