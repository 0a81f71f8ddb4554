// Lookup table of learned vectors: instruction levels, slots and token positions.
// Shapes: table (C, n), indices (N), Y (C, N); backward scatters dY into the table's columns.
#pragma once
#include <vector>

#include "tess/nn/params.hpp"
#include "tess/nn/rng.hpp"

namespace tess::nn {

template <class S>
class Embedding {
 public:
  Embedding() = default;
  Embedding(Params<S>& p, const std::string& name, int C, int n)
      : p_(&p), n_(n), t_(p.add(name, C, n, false)) {}

  // Normal with std `scale`; 0.02 is the usual transformer embedding scale.
  void init(Rng& rng, double scale = 0.02) {
    auto T = p_->w(t_);
    for (Eigen::Index i = 0; i < T.size(); ++i) T.data()[i] = static_cast<S>(scale * rng.normal());
  }

  // Y.col(i) += table.col(idx[i]): adds, so that several embeddings sum into one token.
  void forward_add(const std::vector<int>& idx, Mat<S>& Y) const {
    const auto T = p_->w(t_);
    for (size_t i = 0; i < idx.size(); ++i) Y.col(static_cast<Eigen::Index>(i)) += T.col(idx[i]);
  }

  void backward(const std::vector<int>& idx, const Mat<S>& dY) const {
    auto G = p_->g(t_);
    for (size_t i = 0; i < idx.size(); ++i) G.col(idx[i]) += dY.col(static_cast<Eigen::Index>(i));
  }

  int size() const { return n_; }

 private:
  Params<S>* p_ = nullptr;
  int n_ = 0;
  size_t t_ = 0;
};

}  // namespace tess::nn
