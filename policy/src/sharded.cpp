// Data-parallel loss and gradient over model replicas (see sharded.hpp).
#include "tess/nn/sharded.hpp"

#include <algorithm>
#include <exception>

namespace tess::nn {

void slice_condition(const Condition<float>& cond, const PolicyConfig& c, int b0, int n,
                     Condition<float>& out) {
  const Eigen::Index To = c.obs_tokens, Sl = c.slots();
  out.B = n;
  out.obs = cond.obs.middleCols(b0 * To, n * To);
  out.obs_mask.clear();
  if (!cond.obs_mask.empty())
    out.obs_mask.assign(cond.obs_mask.begin() + b0 * To, cond.obs_mask.begin() + (b0 + n) * To);
  out.proprio = cond.proprio.middleCols(b0, n);
  out.instruction.assign(cond.instruction.begin() + b0 * Sl,
                         cond.instruction.begin() + (b0 + n) * Sl);
}

void slice_batch(const FlowBatch<float>& batch, const PolicyConfig& c, int b0, int n,
                 FlowBatch<float>& out) {
  const Eigen::Index Hc = c.chunk;
  slice_condition(batch.cond, c, b0, n, out.cond);
  out.actions = batch.actions.middleCols(b0 * Hc, n * Hc);
  out.noise = batch.noise.middleCols(b0 * Hc, n * Hc);
  out.t = batch.t.segment(b0, n);
}

ShardedGradient::ShardedGradient(Model<float>& main, int threads) : main_(main) {
  for (int i = 1; i < threads; ++i)
    replicas_.push_back(std::make_unique<Model<float>>(main.config()));
  shards_.resize(static_cast<size_t>(threads));
}

float ShardedGradient::accumulate(Model<float>& m, const FlowBatch<float>& batch, int b0, int b1,
                                  FlowBatch<float>& scratch, Mat<float>* dobs) const {
  const int B = batch.cond.B;
  const Eigen::Index To = main_.config().obs_tokens;
  Mat<float> part_dobs;
  float loss = 0;
  for (int m0 = b0; m0 < b1; m0 += kMicroBatch) {
    const int n = std::min(kMicroBatch, b1 - m0);
    const float share = static_cast<float>(n) / static_cast<float>(B);
    const bool whole = n == B;  // the batch itself, no copy
    if (!whole) slice_batch(batch, main_.config(), m0, n, scratch);
    const FlowBatch<float>& part = whole ? batch : scratch;
    const float l = m.loss(part);
    loss += share * l;
    if (!std::isfinite(l)) continue;
    m.backward(part, share, dobs ? &part_dobs : nullptr);
    if (dobs) dobs->middleCols(m0 * To, n * To) = part_dobs;
  }
  return loss;
}

float ShardedGradient::compute(const FlowBatch<float>& batch, Mat<float>* dobs) {
  const int T = static_cast<int>(shards_.size()), B = batch.cond.B;
  if (dobs)
    dobs->setZero(batch.cond.obs.rows(), batch.cond.obs.cols());  // shards fill their columns
  if (T == 1 || B < T) {
    main_.params().grad.setZero();
    return accumulate(main_, batch, 0, B, shards_[0], dobs);
  }
  // Shard s holds items [s*B/T, (s+1)*B/T).
  std::vector<float> loss(static_cast<size_t>(T));
  std::vector<std::exception_ptr> error(static_cast<size_t>(T));
  for (auto& r : replicas_) r->params().value = main_.params().value;
#pragma omp parallel for schedule(static, 1) num_threads(T)
  for (int s = 0; s < T; ++s) {
    try {
      Model<float>& m = s == 0 ? main_ : *replicas_[static_cast<size_t>(s - 1)];
      m.params().grad.setZero();
      loss[static_cast<size_t>(s)] =
          accumulate(m, batch, s * B / T, (s + 1) * B / T, shards_[static_cast<size_t>(s)], dobs);
    } catch (...) {
      error[static_cast<size_t>(s)] = std::current_exception();
    }
  }
  for (const auto& e : error)
    if (e) std::rethrow_exception(e);
  // Fixed summation order: shard 0, 1, ...
  float total = loss[0];
  for (int s = 1; s < T; ++s) {
    total += loss[static_cast<size_t>(s)];
    main_.params().grad += replicas_[static_cast<size_t>(s - 1)]->params().grad;
  }
  return total;
}

}  // namespace tess::nn
