// The flow-matching policy network: observation tokens, instruction-token Q-Former, proprio
// token, and a transformer head over the action chunk with the flow time added to every token.
// Legend: B batch, To observation tokens, F their features, Sl instruction slots, P proprio,
//         Hc chunk length, A action dims, C width.
#pragma once
#include <stdexcept>
#include <vector>

#include "tess/nn/block.hpp"
#include "tess/nn/config.hpp"
#include "tess/nn/embedding.hpp"
#include "tess/nn/loss.hpp"
#include "tess/nn/time_embedding.hpp"

namespace tess::nn {

// Raised when a forward or backward pass produces NaN or Inf; what() names the layer.
class NonFiniteError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The conditioning inputs of one batch, already normalised.
template <class S>
struct Condition {
  int B = 0;
  Mat<S> obs;                           // (F, B*To)
  std::vector<unsigned char> obs_mask;  // (B*To) 1 = token present, or empty for all present
  Mat<S> proprio;                       // (P, B)
  std::vector<int> instruction;         // (B*Sl) level index of each slot
};

// One training batch: conditioning plus the flow-matching sample x_t = (1 - t) noise + t actions.
template <class S>
struct FlowBatch {
  Condition<S> cond;
  Mat<S> actions;  // (A, B*Hc) normalised target chunk
  Mat<S> noise;    // (A, B*Hc) standard normal
  Vec<S> t;        // (B) flow time in [0, 1]
};

template <class S>
class Model {
 public:
  explicit Model(const PolicyConfig& cfg);
  Model(const Model&) = delete;
  Model& operator=(const Model&) = delete;

  // identity_scale: std of the entity-token and instruction embeddings (obs.pos, instr.*), the
  // features the Q-Former must match to find the instructed entity (TrainOptions::identity_init).
  void init(Rng& rng, double identity_scale = 0.02);
  const PolicyConfig& config() const { return cfg_; }
  Params<S>& params() { return p_; }
  const Params<S>& params() const { return p_; }

  // Encodes the conditioning into the context tokens of the head (kept for velocity/backward).
  void condition(const Condition<S>& c);
  // Velocity field v(x_t, t) for the last conditioning. x (A, B*Hc), t (B), V (A, B*Hc).
  void velocity(const Mat<S>& x, const Vec<S>& t, Mat<S>& V);

  // Mean squared error of the predicted velocity against actions - noise.
  S loss(const FlowBatch<S>& batch);
  // Accumulates scale * dloss/dparams into params().grad for the last loss() call; with
  // `dobs`, also sets it to scale * dloss/d(batch.cond.obs), (F, B*To), for an encoder trained
  // with the policy.
  void backward(const FlowBatch<S>& batch, S scale = S(1), Mat<S>* dobs = nullptr);

  // Check every intermediate for NaN/Inf (costly; used to locate a bad value after the fact).
  void set_check_finite(bool on) { check_ = on; }

 private:
  void check(const Mat<S>& m, const std::string& where) const;

  PolicyConfig cfg_;
  Params<S> p_;
  Linear<S> obs_in_;
  Embedding<S> obs_pos_;
  LayerNorm<S> obs_ln_;
  Embedding<S> level_emb_, slot_emb_;
  std::vector<Block<S>> qformer_;
  Linear<S> proprio_in_;
  LayerNorm<S> cond_ln_;
  Linear<S> act_in_;
  Embedding<S> act_pos_;
  TimeEmbedding<S> time_;
  std::vector<Block<S>> head_;
  LayerNorm<S> out_ln_;
  Linear<S> act_out_;
  bool check_ = false;

  // Saved activations. B the batch of the last condition() call.
  int B_ = 0;
  std::vector<int> obs_pos_idx_, act_pos_idx_, level_idx_, slot_idx_;
  const unsigned char* mask_ = nullptr;
  std::vector<unsigned char> mask_copy_;
  Mat<S> obs_tok_, ctx_;       // (C, B*To)
  std::vector<Mat<S>> q_;      // qformer_layers + 1 of (C, B*Sl)
  Mat<S> prop_tok_;            // (C, B)
  Mat<S> cond_raw_, cond_;     // (C, B*(Sl+1))
  Mat<S> x_t_, temb_;          // (A, B*Hc), (C, B)
  std::vector<Mat<S>> h_;      // head_layers + 1 of (C, B*Hc)
  Mat<S> hn_, pred_, target_;  // (C, B*Hc), (A, B*Hc), (A, B*Hc)
  // Gradients of the activations above, named after them.
  Mat<S> g_pred_, g_hn_, g_h_, g_cond_, g_temb_, g_cond_raw_, g_q_, g_prop_, g_ctx_, g_obs_;
};

}  // namespace tess::nn
