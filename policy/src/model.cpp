// The policy network's forward and backward passes, stage by stage (see model.hpp for shapes).
#include "tess/nn/model.hpp"

#include <string>

namespace tess::nn {

template <class S>
Model<S>::Model(const PolicyConfig& cfg) : cfg_(cfg) {
  cfg_.validate();
  const int C = cfg.width, hidden = cfg.width * cfg.mlp_ratio;
  obs_in_ = Linear<S>(p_, "obs.in", cfg.obs_dim, C);
  obs_pos_ = Embedding<S>(p_, "obs.pos", C, cfg.obs_tokens);
  obs_ln_ = LayerNorm<S>(p_, "obs.ln", C);
  level_emb_ = Embedding<S>(p_, "instr.level", C, cfg.total_levels());
  slot_emb_ = Embedding<S>(p_, "instr.slot", C, cfg.slots());
  for (int l = 0; l < cfg.qformer_layers; ++l)
    qformer_.emplace_back(p_, "qformer." + std::to_string(l), C, cfg.heads, hidden);
  proprio_in_ = Linear<S>(p_, "proprio.in", cfg.proprio_dim, C);
  cond_ln_ = LayerNorm<S>(p_, "cond.ln", C);
  act_in_ = Linear<S>(p_, "head.in", cfg.action_dim, C);
  act_pos_ = Embedding<S>(p_, "head.pos", C, cfg.chunk);
  time_ = TimeEmbedding<S>(p_, "head.time", C);
  for (int l = 0; l < cfg.head_layers; ++l)
    head_.emplace_back(p_, "head." + std::to_string(l), C, cfg.heads, hidden);
  out_ln_ = LayerNorm<S>(p_, "head.ln_out", C);
  act_out_ = Linear<S>(p_, "head.out", C, cfg.action_dim);
  p_.allocate();
}

template <class S>
void Model<S>::init(Rng& rng, double identity_scale) {
  obs_in_.init(rng);
  obs_pos_.init(rng, identity_scale);
  obs_ln_.init();
  level_emb_.init(rng, identity_scale);
  slot_emb_.init(rng, identity_scale);
  for (auto& b : qformer_) b.init(rng);
  proprio_in_.init(rng);
  cond_ln_.init();
  act_in_.init(rng);
  act_pos_.init(rng);
  time_.init(rng);
  for (auto& b : head_) b.init(rng);
  out_ln_.init();
  act_out_.init(rng);
}

template <class S>
void Model<S>::check(const Mat<S>& m, const std::string& where) const {
  if (!check_) return;
  for (Eigen::Index j = 0; j < m.cols(); ++j)
    for (Eigen::Index i = 0; i < m.rows(); ++i)
      if (!std::isfinite(static_cast<double>(m(i, j))))
        throw NonFiniteError("non-finite value " + std::to_string(static_cast<double>(m(i, j))) +
                             " in " + where + " output at (" + std::to_string(i) + ", " +
                             std::to_string(j) + ")");
}

namespace {
[[noreturn]] void bad_shape(const std::string& what, long rows, long cols, long want_rows,
                            long want_cols) {
  throw std::invalid_argument("policy input " + what + " has shape " + std::to_string(rows) + "x" +
                              std::to_string(cols) + ", expected " + std::to_string(want_rows) +
                              "x" + std::to_string(want_cols));
}
}  // namespace

template <class S>
void Model<S>::condition(const Condition<S>& c) {
  const int B = c.B, To = cfg_.obs_tokens, Sl = cfg_.slots(), C = cfg_.width;
  if (B <= 0) throw std::invalid_argument("policy input: batch size must be positive");
  if (c.obs.rows() != cfg_.obs_dim || c.obs.cols() != static_cast<Eigen::Index>(B) * To)
    bad_shape("obs", c.obs.rows(), c.obs.cols(), cfg_.obs_dim, static_cast<long>(B) * To);
  if (c.proprio.rows() != cfg_.proprio_dim || c.proprio.cols() != B)
    bad_shape("proprio", c.proprio.rows(), c.proprio.cols(), cfg_.proprio_dim, B);
  if (c.instruction.size() != static_cast<size_t>(B) * Sl)
    bad_shape("instruction", static_cast<long>(c.instruction.size()), 1, static_cast<long>(B) * Sl,
              1);
  if (!c.obs_mask.empty() && c.obs_mask.size() != static_cast<size_t>(B) * To)
    bad_shape("obs_mask", static_cast<long>(c.obs_mask.size()), 1, static_cast<long>(B) * To, 1);
  B_ = B;

  // Index lists for the embedding lookups.
  obs_pos_idx_.resize(static_cast<size_t>(B) * To);
  for (int i = 0; i < B * To; ++i) obs_pos_idx_[i] = i % To;
  level_idx_.resize(static_cast<size_t>(B) * Sl);
  slot_idx_.resize(static_cast<size_t>(B) * Sl);
  for (int b = 0; b < B; ++b) {
    int offset = 0;
    for (int s = 0; s < Sl; ++s) {
      const int level = c.instruction[static_cast<size_t>(b) * Sl + s];
      if (level < 0 || level >= cfg_.levels[s])
        throw std::invalid_argument("policy input: instruction slot " + std::to_string(s) +
                                    " of batch item " + std::to_string(b) + " has level " +
                                    std::to_string(level) + ", expected 0.." +
                                    std::to_string(cfg_.levels[s] - 1));
      level_idx_[static_cast<size_t>(b) * Sl + s] = offset + level;
      slot_idx_[static_cast<size_t>(b) * Sl + s] = s;
      offset += cfg_.levels[s];
    }
  }
  mask_copy_ = c.obs_mask;
  mask_ = mask_copy_.empty() ? nullptr : mask_copy_.data();

  // Observation tokens: projection + learned token embedding, normalised as attention context.
  obs_in_.forward(c.obs, obs_tok_);
  obs_pos_.forward_add(obs_pos_idx_, obs_tok_);
  obs_ln_.forward(obs_tok_, ctx_);
  check(ctx_, "obs.ln");

  // Instruction tokens (level + slot embedding) query the observation tokens.
  q_.resize(qformer_.size() + 1);
  q_[0].setZero(C, static_cast<Eigen::Index>(B) * Sl);
  level_emb_.forward_add(level_idx_, q_[0]);
  slot_emb_.forward_add(slot_idx_, q_[0]);
  for (size_t l = 0; l < qformer_.size(); ++l) {
    qformer_[l].forward(q_[l], ctx_, B, mask_, q_[l + 1]);
    check(q_[l + 1], "qformer." + std::to_string(l));
  }

  // Context of the head: per batch item, the Sl Q-Former outputs then the proprio token.
  proprio_in_.forward(c.proprio, prop_tok_);
  cond_raw_.resize(C, static_cast<Eigen::Index>(B) * (Sl + 1));
  for (int b = 0; b < B; ++b) {
    cond_raw_.middleCols(static_cast<Eigen::Index>(b) * (Sl + 1), Sl) =
        q_.back().middleCols(static_cast<Eigen::Index>(b) * Sl, Sl);
    cond_raw_.col(static_cast<Eigen::Index>(b) * (Sl + 1) + Sl) = prop_tok_.col(b);
  }
  cond_ln_.forward(cond_raw_, cond_);
  check(cond_, "cond.ln");
}

template <class S>
void Model<S>::velocity(const Mat<S>& x, const Vec<S>& t, Mat<S>& V) {
  const int B = B_, Hc = cfg_.chunk;
  if (x.rows() != cfg_.action_dim || x.cols() != static_cast<Eigen::Index>(B) * Hc)
    bad_shape("action chunk", x.rows(), x.cols(), cfg_.action_dim, static_cast<long>(B) * Hc);
  if (t.size() != B) bad_shape("flow time", t.size(), 1, B, 1);
  act_pos_idx_.resize(static_cast<size_t>(B) * Hc);
  for (int i = 0; i < B * Hc; ++i) act_pos_idx_[i] = i % Hc;

  // Action tokens: projection + position embedding + flow-time embedding.
  h_.resize(head_.size() + 1);
  act_in_.forward(x, h_[0]);
  act_pos_.forward_add(act_pos_idx_, h_[0]);
  time_.forward(t, temb_);
  for (int b = 0; b < B; ++b)
    h_[0].middleCols(static_cast<Eigen::Index>(b) * Hc, Hc).colwise() += temb_.col(b);
  check(h_[0], "head.in");
  for (size_t l = 0; l < head_.size(); ++l) {
    head_[l].forward(h_[l], cond_, B, nullptr, h_[l + 1]);
    check(h_[l + 1], "head." + std::to_string(l));
  }
  out_ln_.forward(h_.back(), hn_);
  act_out_.forward(hn_, V);
  check(V, "head.out");
}

template <class S>
S Model<S>::loss(const FlowBatch<S>& batch) {
  condition(batch.cond);
  const int B = B_, Hc = cfg_.chunk;
  const Eigen::Index n = static_cast<Eigen::Index>(B) * Hc;
  if (batch.actions.rows() != cfg_.action_dim || batch.actions.cols() != n)
    bad_shape("actions", batch.actions.rows(), batch.actions.cols(), cfg_.action_dim, n);
  if (batch.noise.rows() != cfg_.action_dim || batch.noise.cols() != n)
    bad_shape("noise", batch.noise.rows(), batch.noise.cols(), cfg_.action_dim, n);
  // Linear path from noise (t = 0) to the data (t = 1); its velocity is actions - noise.
  x_t_.resize(cfg_.action_dim, n);
  for (int b = 0; b < B; ++b) {
    const S tb = batch.t[b];
    x_t_.middleCols(static_cast<Eigen::Index>(b) * Hc, Hc) =
        (S(1) - tb) * batch.noise.middleCols(static_cast<Eigen::Index>(b) * Hc, Hc) +
        tb * batch.actions.middleCols(static_cast<Eigen::Index>(b) * Hc, Hc);
  }
  target_ = batch.actions - batch.noise;
  velocity(x_t_, batch.t, pred_);
  return mse_forward(pred_, target_);
}

template <class S>
void Model<S>::backward(const FlowBatch<S>& batch, S scale, Mat<S>* dobs_in) {
  const int B = B_, Hc = cfg_.chunk, Sl = cfg_.slots(), C = cfg_.width;
  // Gradient buffers are members, reused from step to step.
  Mat<S>&dpred = g_pred_, &dhn = g_hn_, &dh = g_h_, &dcond = g_cond_, &dtemb = g_temb_,
  &dcond_raw = g_cond_raw_, &dq = g_q_, &dprop = g_prop_, &dctx = g_ctx_, &dobs = g_obs_;
  mse_backward(pred_, target_, dpred, scale);
  act_out_.backward(hn_, dpred, &dhn, true);
  dh.setZero(C, dpred.cols());
  out_ln_.backward(dhn, dh);

  // Head blocks, last to first; every block adds into the context gradient.
  dcond.setZero(C, cond_.cols());
  for (size_t l = head_.size(); l-- > 0;) head_[l].backward(cond_, B, dh, dcond);
  dtemb.resize(C, B);
  for (int b = 0; b < B; ++b)
    dtemb.col(b) = dh.middleCols(static_cast<Eigen::Index>(b) * Hc, Hc).rowwise().sum();
  time_.backward(dtemb);
  act_pos_.backward(act_pos_idx_, dh);
  act_in_.backward(x_t_, dh, nullptr);

  // Split the context gradient into the Q-Former outputs and the proprio token.
  dcond_raw.setZero(C, cond_.cols());
  cond_ln_.backward(dcond, dcond_raw);
  dq.resize(C, static_cast<Eigen::Index>(B) * Sl);
  dprop.resize(C, B);
  for (int b = 0; b < B; ++b) {
    dq.middleCols(static_cast<Eigen::Index>(b) * Sl, Sl) =
        dcond_raw.middleCols(static_cast<Eigen::Index>(b) * (Sl + 1), Sl);
    dprop.col(b) = dcond_raw.col(static_cast<Eigen::Index>(b) * (Sl + 1) + Sl);
  }
  proprio_in_.backward(batch.cond.proprio, dprop, nullptr);

  dctx.setZero(C, ctx_.cols());
  for (size_t l = qformer_.size(); l-- > 0;) qformer_[l].backward(ctx_, B, dq, dctx);
  level_emb_.backward(level_idx_, dq);
  slot_emb_.backward(slot_idx_, dq);

  dobs.setZero(C, ctx_.cols());
  obs_ln_.backward(dctx, dobs);
  obs_pos_.backward(obs_pos_idx_, dobs);
  obs_in_.backward(batch.cond.obs, dobs, dobs_in, true);
}

template class Model<float>;
template class Model<double>;

}  // namespace tess::nn
