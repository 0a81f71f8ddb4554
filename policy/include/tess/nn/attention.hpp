// Multi-head scaled dot-product attention: self (context = input) or cross, with key masks.
// Legend: B batch, Tq query tokens per item, Tk key tokens per item, C width, H heads, D = C/H.
// Shapes: X (C, B*Tq), ctx (Cc, B*Tk), Q and O (C, B*Tq), K and V (C, B*Tk),
//         P (B*H*Tq, Tk) softmax weights, one row per query (item-major, then head, then query),
//         key_mask (B*Tk) 1 = attend. Queries along rows let the softmax run over the whole
//         matrix at once, vectorised across queries, rather than per short column.
#pragma once
#include <limits>
#include <stdexcept>

#include "tess/nn/linear.hpp"

namespace tess::nn {

template <class S>
class Attention {
 public:
  Attention() = default;
  Attention(Params<S>& p, const std::string& name, int C, int Cc, int heads)
      : q_(p, name + ".q", C, C),
        k_(p, name + ".k", Cc, C, false),
        v_(p, name + ".v", Cc, C),
        o_(p, name + ".o", C, C),
        C_(C),
        H_(heads) {
    if (heads <= 0 || C % heads != 0)
      throw std::invalid_argument(name + ": width " + std::to_string(C) +
                                  " is not a multiple of heads " + std::to_string(heads));
  }

  void init(Rng& rng) {
    q_.init(rng);
    k_.init(rng);
    v_.init(rng);
    o_.init(rng);
  }

  // The key projection has no bias: it would add the same score to every key of a query, which
  // the softmax ignores, so it could never learn.
  // Y = Wo concat_h softmax(K_h^T Q_h / sqrt(D) + mask) applied to V_h, per batch item.
  void forward(const Mat<S>& X, const Mat<S>& ctx, int B, const unsigned char* key_mask,
               Mat<S>& Y) {
    attend(X, ctx, B, key_mask);
    o_.forward(O_, Y);
  }

  // Y += the same: the residual form used by the transformer blocks.
  void forward_add(const Mat<S>& X, const Mat<S>& ctx, int B, const unsigned char* key_mask,
                   Mat<S>& Y) {
    attend(X, ctx, B, key_mask);
    o_.forward_add(O_, Y);
  }

  // dX += dL/dX, dctx += dL/dctx (the same matrix for self-attention); inputs as in forward.
  // With overwrite, the query path sets dX instead of adding to it (it runs first, so for
  // self-attention the key and value paths then add to that).
  void backward(const Mat<S>& X, const Mat<S>& ctx, int B, const Mat<S>& dY, Mat<S>& dX,
                Mat<S>& dctx, bool overwrite = false) {
    const int Tq = static_cast<int>(X.cols()) / B, Tk = static_cast<int>(ctx.cols()) / B,
              D = C_ / H_;
    o_.backward(O_, dY, &dO_, true);
    dQ_.resize(C_, X.cols());
    dK_.resize(C_, ctx.cols());
    dV_.resize(C_, ctx.cols());
    dP_.resize(P_.rows(), P_.cols());
    // Every (item, head) block of dQ, dK, dV and dP is written by exactly one iteration.
    for (int bh = 0; bh < B * H_; ++bh) {
      const int b = bh / H_, h = bh % H_;
      const auto Pb = P_.middleRows(static_cast<Eigen::Index>(bh) * Tq, Tq);
      const auto dOb = dO_.block(h * D, b * Tq, D, Tq);
      dV_.block(h * D, b * Tk, D, Tk).noalias() = dOb * Pb;
      dP_.middleRows(static_cast<Eigen::Index>(bh) * Tq, Tq).noalias() =
          dOb.transpose() * V_.block(h * D, b * Tk, D, Tk);
    }
    // Softmax backward per query row: dS = P * (dP - sum(P * dP)), with the score scale.
    dot_ = P_.cwiseProduct(dP_).rowwise().sum();
    dP_.array() = P_.array() * (dP_.colwise() - dot_).array() * scale(D);
    for (int bh = 0; bh < B * H_; ++bh) {
      const int b = bh / H_, h = bh % H_;
      const auto dS = dP_.middleRows(static_cast<Eigen::Index>(bh) * Tq, Tq);
      dQ_.block(h * D, b * Tq, D, Tq).noalias() = K_.block(h * D, b * Tk, D, Tk) * dS.transpose();
      dK_.block(h * D, b * Tk, D, Tk).noalias() = Q_.block(h * D, b * Tq, D, Tq) * dS;
    }
    q_.backward(X, dQ_, &dX, overwrite);
    k_.backward(ctx, dK_, &dctx);
    v_.backward(ctx, dV_, &dctx);
  }

 private:
  static S scale(int D) { return S(1) / std::sqrt(static_cast<S>(D)); }

  // The attention itself, up to the output projection: fills Q_, K_, V_, P_ and O_.
  void attend(const Mat<S>& X, const Mat<S>& ctx, int B, const unsigned char* key_mask) {
    const int Tq = static_cast<int>(X.cols()) / B, Tk = static_cast<int>(ctx.cols()) / B,
              D = C_ / H_;
    q_.forward(X, Q_);
    k_.forward(ctx, K_);
    v_.forward(ctx, V_);
    P_.resize(static_cast<Eigen::Index>(B) * H_ * Tq, Tk);
    O_.resize(C_, X.cols());
    if (key_mask) check_mask(key_mask, B, Tk);
    for (int bh = 0; bh < B * H_; ++bh) {
      const int b = bh / H_, h = bh % H_;
      P_.middleRows(static_cast<Eigen::Index>(bh) * Tq, Tq).noalias() =
          Q_.block(h * D, b * Tq, D, Tq).transpose() * K_.block(h * D, b * Tk, D, Tk);
    }
    P_ *= scale(D);
    if (key_mask)
      for (int b = 0; b < B; ++b)
        for (int j = 0; j < Tk; ++j)
          if (!key_mask[b * Tk + j])
            P_.col(j)
                .segment(static_cast<Eigen::Index>(b) * H_ * Tq, H_ * Tq)
                .setConstant(-std::numeric_limits<S>::infinity());
    // Softmax over each row (query), stabilised by the row's maximum.
    row_ = P_.rowwise().maxCoeff();
    P_ = (P_.colwise() - row_).array().exp();
    row_ = P_.rowwise().sum();
    P_.array().colwise() /= row_.array();
    for (int bh = 0; bh < B * H_; ++bh) {
      const int b = bh / H_, h = bh % H_;
      O_.block(h * D, b * Tq, D, Tq).noalias() =
          V_.block(h * D, b * Tk, D, Tk) *
          P_.middleRows(static_cast<Eigen::Index>(bh) * Tq, Tq).transpose();
    }
  }

  // A query that may attend to nothing has no defined softmax.
  static void check_mask(const unsigned char* key_mask, int B, int Tk) {
    for (int b = 0; b < B; ++b) {
      int kept = 0;
      for (int j = 0; j < Tk; ++j) kept += key_mask[b * Tk + j] ? 1 : 0;
      if (kept == 0)
        throw std::invalid_argument("attention: every key of batch item " + std::to_string(b) +
                                    " is masked");
    }
  }

  Linear<S> q_, k_, v_, o_;
  int C_ = 0, H_ = 1;
  Mat<S> Q_, K_, V_, P_, O_, dO_, dQ_, dK_, dV_, dP_;
  Vec<S> row_, dot_;  // (B*H*Tq) per-query softmax statistics
};

}  // namespace tess::nn
