// The training data interface: demos with per-step observation tokens, proprio, instruction and
// actions, and the 16-step windows cut from them.
// Every per-step array is column-per-step, which is the memory layout of robomimic's row-major
// (T, dim) HDF5 datasets, so they copy in directly.
#pragma once
#include <cstdint>
#include <vector>

#include "tess/base/eigen.hpp"
#include "tess/nn/config.hpp"

namespace tess::nn {

struct Demo {
  Eigen::MatrixXf obs;           // (To*F, T): step t holds To tokens of F features, token-major
  Eigen::MatrixXf proprio;       // (P, T): eef pos 3, eef quat 4, gripper qpos 2
  Eigen::MatrixXf actions;       // (A, T) in [-1, 1]
  std::vector<int> instruction;  // (Sl) level of each instruction factor slot
  // Only when the pose encoder trains with the policy: each step's camera images, step-major,
  // then camera (agentview, eye-in-hand), then H x W x 3 RGB. `obs` holds the frozen encoder's
  // estimates of them, which the normalisation is computed from.
  std::vector<uint8_t> frames;
  int steps() const { return static_cast<int>(actions.cols()); }
};

struct Dataset {
  std::vector<Demo> demos;
};

// Throws std::invalid_argument naming the demo, the array and the step of the first problem:
// wrong shape, NaN/Inf, action outside [-1, 1], instruction level out of range, empty demo.
void validate(const Dataset& data, const PolicyConfig& cfg);

// A training sample: the observation at `start` and the actions start .. start+chunk-1, the ones
// past the end of the demo repeated from its last action (as robomimic pads).
struct Window {
  int demo = 0, start = 0;
};
std::vector<Window> windows(const Dataset& data);

// The steps where a demo's next choice begins: step 0, and every step where the gripper command
// (action dim 6, robosuite's sign: > 0 closes) opens after closing and closes again later, i.e. an
// object was just let go and another stage (an object, a button) follows. The last release ends
// the task, and the windows after it are mostly padding, so it is not one. With `grasps`, also
// every step where the command turns to close: there the carried object's destination (a
// receptacle) begins to decide.
std::vector<int> stage_starts(const Demo& demo, bool grasps = false);

// The windows starting in the first start_steps steps of every stage, each once, demo by demo.
std::vector<Window> stage_start_windows(const Dataset& data, int start_steps, bool grasps = false);

// The stage-start windows' extra draws per epoch, for start_repeat draws in all. A demo's k stage
// starts share them: each of its start windows is drawn round(start_repeat / k) times (at least
// once), so a demo's decisive windows weigh the same whatever its number of stages. In repeat
// order, then demo order: for one-stage demos, stage_start_windows() start_repeat - 1 times.
std::vector<Window> extra_start_windows(const Dataset& data, int start_steps, int start_repeat,
                                        bool grasps = false);

}  // namespace tess::nn
