// Pre-norm transformer block: self-attention, cross-attention to a context, GELU MLP, each with
// a residual. Used by both the Q-Former (context = observation tokens) and the action head
// (context = Q-Former outputs + proprio token).
// Shapes: X, Y (C, B*T), ctx (C, B*Tk), key_mask (B*Tk) or null.
#pragma once
#include "tess/nn/attention.hpp"
#include "tess/nn/layer_norm.hpp"
#include "tess/nn/mlp.hpp"

namespace tess::nn {

template <class S>
class Block {
 public:
  Block() = default;
  Block(Params<S>& p, const std::string& name, int C, int heads, int mlp_hidden)
      : ln1_(p, name + ".ln1", C),
        sa_(p, name + ".self", C, C, heads),
        ln2_(p, name + ".ln2", C),
        ca_(p, name + ".cross", C, C, heads),
        ln3_(p, name + ".ln3", C),
        mlp_(p, name + ".mlp", C, mlp_hidden, C) {}

  void init(Rng& rng) {
    ln1_.init();
    sa_.init(rng);
    ln2_.init();
    ca_.init(rng);
    ln3_.init();
    mlp_.init(rng);
  }

  // x1 = x + SA(LN1 x); x2 = x1 + CA(LN2 x1, ctx); y = x2 + MLP(LN3 x2). Each sublayer adds
  // its output into Y, which holds x1, then x2, then y.
  void forward(const Mat<S>& X, const Mat<S>& ctx, int B, const unsigned char* key_mask,
               Mat<S>& Y) {
    ln1_.forward(X, a1_);
    Y = X;
    sa_.forward_add(a1_, a1_, B, nullptr, Y);
    ln2_.forward(Y, a2_);
    ca_.forward_add(a2_, ctx, B, key_mask, Y);
    ln3_.forward(Y, a3_);
    mlp_.forward_add(a3_, Y);
  }

  // In place: d holds dL/dY on entry and dL/dX on return; dctx += dL/dctx. Each residual passes
  // d through unchanged and the sublayer's input gradient is added to it.
  void backward(const Mat<S>& ctx, int B, Mat<S>& d, Mat<S>& dctx) {
    mlp_.backward(a3_, d, t_, true);
    ln3_.backward(t_, d);  // d = dL/dx2
    ca_.backward(a2_, ctx, B, d, t_, dctx, true);
    ln2_.backward(t_, d);  // d = dL/dx1
    sa_.backward(a1_, a1_, B, d, t_, t_, true);
    ln1_.backward(t_, d);  // d = dL/dx
  }

 private:
  LayerNorm<S> ln1_;
  Attention<S> sa_;
  LayerNorm<S> ln2_;
  Attention<S> ca_;
  LayerNorm<S> ln3_;
  Mlp<S> mlp_;
  Mat<S> a1_, a2_, a3_, t_;
};

}  // namespace tess::nn
