// Validation and description of the network configuration.
#include "tess/nn/config.hpp"

#include <numeric>
#include <sstream>
#include <stdexcept>

namespace tess::nn {

int PolicyConfig::total_levels() const { return std::accumulate(levels.begin(), levels.end(), 0); }

void PolicyConfig::validate() const {
  auto positive = [](int v, const char* name) {
    if (v <= 0)
      throw std::invalid_argument(std::string("policy config: ") + name +
                                  " must be positive, got " + std::to_string(v));
  };
  positive(obs_tokens, "obs_tokens");
  positive(obs_dim, "obs_dim");
  positive(proprio_dim, "proprio_dim");
  positive(action_dim, "action_dim");
  positive(chunk, "chunk");
  positive(width, "width");
  positive(heads, "heads");
  positive(qformer_layers, "qformer_layers");
  positive(head_layers, "head_layers");
  positive(mlp_ratio, "mlp_ratio");
  if (levels.empty())
    throw std::invalid_argument(
        "policy config: levels is empty (need one entry per instruction slot)");
  for (size_t s = 0; s < levels.size(); ++s)
    if (levels[s] <= 0)
      throw std::invalid_argument("policy config: levels[" + std::to_string(s) +
                                  "] must be positive, got " + std::to_string(levels[s]));
  if (relative_positions && (obs_dim < 3 || proprio_dim < 3))
    throw std::invalid_argument(
        "policy config: relative_positions needs obs_dim and proprio_dim of at least 3, got " +
        std::to_string(obs_dim) + " and " + std::to_string(proprio_dim));
  if (width % heads != 0 || width % 2 != 0)
    throw std::invalid_argument("policy config: width " + std::to_string(width) +
                                " must be even and a multiple of heads " + std::to_string(heads));
}

std::string PolicyConfig::describe() const {
  std::ostringstream os;
  os << "obs " << obs_tokens << "x" << obs_dim << ", levels [";
  for (size_t s = 0; s < levels.size(); ++s) os << (s ? " " : "") << levels[s];
  os << "], proprio " << proprio_dim << ", chunk " << chunk << "x" << action_dim << ", width "
     << width << ", heads " << heads << ", qformer " << qformer_layers << ", head " << head_layers
     << ", mlp x" << mlp_ratio;
  if (relative_positions) os << ", relative positions";
  return os.str();
}

}  // namespace tess::nn
