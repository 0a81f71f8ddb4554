// One flat buffer of parameters and one of gradients; layers own named slices of it, so the
// optimizer, checkpoints, freezing and the PyTorch export all see the same list of tensors.
#pragma once
#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>
#include "tess/base/eigen.hpp"

namespace tess::nn {

template <class S>
using Mat = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;  // column-major: one column a token
template <class S>
using Vec = Eigen::Matrix<S, Eigen::Dynamic, 1>;

// A named tensor in the flat buffer: rows x cols, column-major, starting at offset.
struct ParamEntry {
  std::string name;
  int rows = 0, cols = 0;
  size_t offset = 0;
  bool decay = true;  // weight decay applies to matrices, not to biases, norms or embeddings
  size_t size() const { return static_cast<size_t>(rows) * static_cast<size_t>(cols); }
};

// Layers register their tensors while the model is built; allocate() then sizes the buffers.
template <class S>
class Params {
 public:
  size_t add(const std::string& name, int rows, int cols, bool decay) {
    if (allocated_) throw std::logic_error("Params::add after allocate: " + name);
    entries_.push_back({name, rows, cols, total_, decay});
    total_ += entries_.back().size();
    return entries_.size() - 1;
  }
  void allocate() {
    value.setZero(static_cast<Eigen::Index>(total_));
    grad.setZero(static_cast<Eigen::Index>(total_));
    allocated_ = true;
  }
  size_t size() const { return total_; }
  const std::vector<ParamEntry>& entries() const { return entries_; }
  const ParamEntry& entry(size_t id) const { return entries_[id]; }

  Eigen::Map<Mat<S>> w(size_t id) { return map(value, id); }
  Eigen::Map<Mat<S>> g(size_t id) { return map(grad, id); }
  Eigen::Map<const Mat<S>> w(size_t id) const {
    const ParamEntry& e = entries_[id];
    return Eigen::Map<const Mat<S>>(value.data() + e.offset, e.rows, e.cols);
  }

  Vec<S> value;  // (size) parameters
  Vec<S> grad;   // (size) gradients, accumulated by the backward passes

 private:
  Eigen::Map<Mat<S>> map(Vec<S>& buf, size_t id) {
    const ParamEntry& e = entries_[id];
    return Eigen::Map<Mat<S>>(buf.data() + e.offset, e.rows, e.cols);
  }
  std::vector<ParamEntry> entries_;
  size_t total_ = 0;
  bool allocated_ = false;
};

}  // namespace tess::nn
