// Validation of training data and the list of action windows.
#include "tess/nn/data.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace tess::nn {

namespace {
void check_finite(const Eigen::MatrixXf& m, const std::string& what) {
  for (Eigen::Index t = 0; t < m.cols(); ++t)
    for (Eigen::Index i = 0; i < m.rows(); ++i)
      if (!std::isfinite(m(i, t)))
        throw std::invalid_argument(what + " has a non-finite value at step " + std::to_string(t) +
                                    ", dim " + std::to_string(i));
}
}  // namespace

void validate(const Dataset& data, const PolicyConfig& cfg) {
  cfg.validate();
  if (data.demos.empty()) throw std::invalid_argument("policy data: no demos");
  for (size_t d = 0; d < data.demos.size(); ++d) {
    const Demo& demo = data.demos[d];
    const std::string name = "policy data: demo " + std::to_string(d);
    const long T = demo.actions.cols();
    if (T == 0) throw std::invalid_argument(name + " has no steps");
    auto shape = [&](const Eigen::MatrixXf& m, long rows, const char* what) {
      if (m.rows() != rows || m.cols() != T)
        throw std::invalid_argument(name + " " + what + " has shape " + std::to_string(m.rows()) +
                                    "x" + std::to_string(m.cols()) + ", expected " +
                                    std::to_string(rows) + "x" + std::to_string(T));
    };
    shape(demo.actions, cfg.action_dim, "actions");
    shape(demo.proprio, cfg.proprio_dim, "proprio");
    shape(demo.obs, static_cast<long>(cfg.obs_tokens) * cfg.obs_dim, "obs");
    check_finite(demo.actions, name + " actions");
    check_finite(demo.proprio, name + " proprio");
    check_finite(demo.obs, name + " obs");
    for (Eigen::Index t = 0; t < T; ++t)
      for (Eigen::Index i = 0; i < demo.actions.rows(); ++i)
        if (std::abs(demo.actions(i, t)) > 1.0f)
          throw std::invalid_argument(name + " action " + std::to_string(demo.actions(i, t)) +
                                      " at step " + std::to_string(t) + ", dim " +
                                      std::to_string(i) + " is outside [-1, 1]");
    if (demo.instruction.size() != static_cast<size_t>(cfg.slots()))
      throw std::invalid_argument(name + " instruction has " +
                                  std::to_string(demo.instruction.size()) + " slots, expected " +
                                  std::to_string(cfg.slots()));
    for (int s = 0; s < cfg.slots(); ++s)
      if (demo.instruction[s] < 0 || demo.instruction[s] >= cfg.levels[s])
        throw std::invalid_argument(name + " instruction slot " + std::to_string(s) +
                                    " has level " + std::to_string(demo.instruction[s]) +
                                    ", expected 0.." + std::to_string(cfg.levels[s] - 1));
  }
}

std::vector<Window> windows(const Dataset& data) {
  std::vector<Window> w;
  for (size_t d = 0; d < data.demos.size(); ++d)
    for (int s = 0; s < data.demos[d].steps(); ++s) w.push_back({static_cast<int>(d), s});
  return w;
}

std::vector<int> stage_starts(const Demo& demo, bool grasps) {
  auto closed = [&](int t) { return demo.actions(6, t) > 0; };
  std::vector<int> starts{0};
  int last_grasp = -1;
  for (int t = 1; t < demo.steps(); ++t)
    if (closed(t) && !closed(t - 1)) last_grasp = t;
  for (int t = 1; t < last_grasp; ++t)
    if (closed(t - 1) && !closed(t)) starts.push_back(t);
  if (grasps) {
    for (int t = 1; t < demo.steps(); ++t)
      if (closed(t) && !closed(t - 1)) starts.push_back(t);
    std::sort(starts.begin(), starts.end());
  }
  return starts;
}

std::vector<Window> stage_start_windows(const Dataset& data, int start_steps, bool grasps) {
  std::vector<Window> w;
  for (size_t d = 0; d < data.demos.size(); ++d) {
    const int steps = data.demos[d].steps();
    std::vector<char> taken(static_cast<size_t>(steps),
                            0);  // stages closer than start_steps share windows
    for (int s : stage_starts(data.demos[d], grasps))
      for (int t = s; t < std::min(s + start_steps, steps); ++t)
        if (!taken[static_cast<size_t>(t)]) {
          taken[static_cast<size_t>(t)] = 1;
          w.push_back({static_cast<int>(d), t});
        }
  }
  return w;
}

std::vector<Window> extra_start_windows(const Dataset& data, int start_steps, int start_repeat,
                                        bool grasps) {
  std::vector<int> draws(data.demos.size());
  for (size_t d = 0; d < data.demos.size(); ++d) {
    const double stages = static_cast<double>(stage_starts(data.demos[d], grasps).size());
    draws[d] = std::max(1, static_cast<int>(std::lround(start_repeat / stages)));
  }
  const std::vector<Window> once = stage_start_windows(data, start_steps, grasps);
  std::vector<Window> extra;
  for (int r = 1; r < start_repeat; ++r)
    for (const Window& w : once)
      if (r < draws[static_cast<size_t>(w.demo)]) extra.push_back(w);
  return extra;
}

}  // namespace tess::nn
