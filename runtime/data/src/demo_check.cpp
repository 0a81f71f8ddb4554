// Validation of an in-memory demo, with messages naming the key it would be stored under.
#include "demo_check.hpp"

#include <cmath>
#include <sstream>

namespace tess::data {

namespace {

void check_size(size_t size, long rows, long columns, const Where& w, const std::string& key) {
  if (static_cast<long>(size) != rows * columns) {
    std::ostringstream s;
    s << "expected " << rows << " x " << columns << " = " << rows * columns << " values, found "
      << size;
    fail(w.file, w.at(key), s.str());
  }
}

// Columns of a (T, n) array whose n is free; it must divide evenly and be at least 1.
int columns_of(size_t size, long steps, const Where& w, const std::string& key) {
  if (size == 0 || size % steps != 0)
    fail(w.file, w.at(key),
         std::to_string(size) + " values is not a whole number (>= 1) of rows for " +
             std::to_string(steps) + " steps");
  return static_cast<int>(size / steps);
}

template <class T>
void check_finite(const std::vector<T>& v, long columns, const Where& w, const std::string& key) {
  for (size_t i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i])) {
      std::ostringstream s;
      s << "value [" << i / columns << "][" << i % columns << "] is " << v[i];
      fail(w.file, w.at(key), s.str());
    }
}

}  // namespace

Dims check_demo(const DemoRecord& d, const Where& w) {
  if (d.steps < 1)
    fail(w.file, w.key, "a demo needs at least one step, got " + std::to_string(d.steps));
  if (d.task.empty()) fail(w.file, w.key, "the demo has no task name");
  if (d.factors.size() != d.tuple.size())
    fail(w.file, w.key,
         std::to_string(d.factors.size()) + " factors but " + std::to_string(d.tuple.size()) +
             " levels in the tuple");
  if (d.attempts < 1)
    fail(w.file, w.key, "attempts must be at least 1, got " + std::to_string(d.attempts));
  const long T = d.steps;
  Dims dims;
  check_size(d.actions.size(), T, kActionDim, w, "actions");
  check_size(d.rewards.size(), T, 1, w, "rewards");
  check_size(d.dones.size(), T, 1, w, "dones");
  dims.state = columns_of(d.states.size(), T, w, "states");
  check_size(d.robot0_eef_pos.size(), T, 3, w, "obs/robot0_eef_pos");
  check_size(d.robot0_eef_quat.size(), T, 4, w, "obs/robot0_eef_quat");
  check_size(d.robot0_gripper_qpos.size(), T, 2, w, "obs/robot0_gripper_qpos");
  dims.object = columns_of(d.object.size(), T, w, "obs/object");
  if (d.image_height < 0 || d.image_width < 0 || (d.image_height == 0) != (d.image_width == 0))
    fail(
        w.file, w.key,
        "bad image size " + std::to_string(d.image_height) + " x " + std::to_string(d.image_width));
  dims.height = d.image_height;
  dims.width = d.image_width;
  const long pixels = 3L * d.image_height * d.image_width;
  check_size(d.agentview_image.size(), T, pixels, w, "obs/agentview_image");
  check_size(d.robot0_eye_in_hand_image.size(), T, pixels, w, "obs/robot0_eye_in_hand_image");

  check_finite(d.actions, kActionDim, w, "actions");
  for (size_t i = 0; i < d.actions.size(); ++i)
    if (d.actions[i] < -1.0f || d.actions[i] > 1.0f) {
      std::ostringstream s;
      s << "value [" << i / kActionDim << "][" << i % kActionDim << "] = " << d.actions[i]
        << " is outside [-1, 1]";
      fail(w.file, w.at("actions"), s.str());
    }
  check_finite(d.rewards, 1, w, "rewards");
  for (size_t t = 0; t < d.dones.size(); ++t)
    if (d.dones[t] > 1)
      fail(w.file, w.at("dones"),
           "value [" + std::to_string(t) + "] is " + std::to_string(d.dones[t]) + ", not 0 or 1");
  check_finite(d.states, dims.state, w, "states");
  check_finite(d.robot0_eef_pos, 3, w, "obs/robot0_eef_pos");
  check_finite(d.robot0_eef_quat, 4, w, "obs/robot0_eef_quat");
  check_finite(d.robot0_gripper_qpos, 2, w, "obs/robot0_gripper_qpos");
  check_finite(d.object, dims.object, w, "obs/object");
  return dims;
}

}  // namespace tess::data
