// Synthetic demos with realistic shapes for the data tests and benchmark: images that look like
// rendered frames (flat, shaded regions and a few moving shapes), smooth actions in [-1, 1].
#pragma once
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "tess/data/dataset.hpp"

namespace tess::data::testing {

// One frame: a wall and a table lit with smooth gradients, and `boxes` shaded rectangles that
// drift with t (no noise: the renderer has none).
inline void draw_frame(std::uint8_t* rgb, int h, int w, double t, std::uint64_t seed, int boxes) {
  std::mt19937_64 g(seed);
  auto unit = [&g] { return static_cast<double>(g() >> 11) * 0x1.0p-53; };
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      std::uint8_t* p = rgb + 3 * (y * w + x);
      const bool table = y > h * 2 / 5;
      const int shade = (y * 40) / h + (x * 24) / w;
      p[0] = static_cast<std::uint8_t>(table ? 120 + shade : 180 - shade);
      p[1] = static_cast<std::uint8_t>(table ? 90 + shade : 190 - shade);
      p[2] = static_cast<std::uint8_t>(table ? 60 + shade : 200 - shade);
    }
  for (int b = 0; b < boxes; ++b) {
    const double cx = w * (0.2 + 0.6 * unit()) + 6 * std::sin(t + b);
    const double cy = h * (0.5 + 0.4 * unit()) + 4 * std::cos(0.7 * t + b);
    const int half = 4 + static_cast<int>(6 * unit());
    const std::uint8_t c[3] = {static_cast<std::uint8_t>(g()), static_cast<std::uint8_t>(g()),
                               static_cast<std::uint8_t>(g())};
    for (int y = static_cast<int>(cy) - half; y < static_cast<int>(cy) + half; ++y)
      for (int x = static_cast<int>(cx) - half; x < static_cast<int>(cx) + half; ++x) {
        if (y < 0 || y >= h || x < 0 || x >= w) continue;
        std::uint8_t* p = rgb + 3 * (y * w + x);
        const double lit = 0.75 + 0.25 * (cy + half - y) / (2.0 * half);  // light from above
        for (int k = 0; k < 3; ++k)
          p[k] = static_cast<std::uint8_t>(std::min(255.0, c[k] * lit + 10));
      }
  }
}

struct SyntheticShape {
  int steps = 40;
  int height = 84, width = 84;  // 0 x 0: no cameras
  int state_dim = 45, object_dim = 28;
};

inline DemoRecord synthetic_demo(std::uint64_t seed, const std::vector<std::string>& tuple,
                                 SyntheticShape s = {}) {
  DemoRecord d;
  d.task = "pick_place_press";
  d.factors = {"obj", "cont", "button"};
  d.factors.resize(tuple.size(), "extra");
  d.tuple = tuple;
  d.seed = seed;
  d.attempts = 1 + static_cast<int>(seed % 3 == 0);
  d.steps = s.steps;
  d.image_height = s.height;
  d.image_width = s.width;
  const int T = s.steps;
  std::mt19937_64 g(seed * 7919 + 1);
  auto unit = [&g] { return static_cast<double>(g() >> 11) * 0x1.0p-53; };
  const double phase = 6.28 * unit();
  for (int t = 0; t < T; ++t) {
    for (int k = 0; k < 7; ++k)
      d.actions.push_back(static_cast<float>(0.9 * std::sin(0.1 * t + phase + k)));
    d.rewards.push_back(t == T - 1 ? 1.0 : 0.0);
    d.dones.push_back(t == T - 1 ? 1 : 0);
    for (int k = 0; k < s.state_dim; ++k)
      d.states.push_back(std::cos(0.05 * t * (k + 1)) + unit() * 1e-3);
    for (int k = 0; k < 3; ++k) d.robot0_eef_pos.push_back(0.1 * std::sin(0.03 * t + k));
    const double yaw = 0.02 * t;
    for (double q : {0.0, 0.0, std::sin(yaw / 2), std::cos(yaw / 2)})
      d.robot0_eef_quat.push_back(q);
    for (int k = 0; k < 2; ++k)
      d.robot0_gripper_qpos.push_back((k ? -1 : 1) * 0.02 * (t % 20) / 20.0);
    for (int k = 0; k < s.object_dim; ++k)
      d.object.push_back(0.3 * std::sin(0.01 * t + k) + unit());
  }
  const size_t frame = 3u * s.height * s.width;
  d.agentview_image.resize(frame * T);
  d.robot0_eye_in_hand_image.resize(frame * T);
  if (frame)
    for (int t = 0; t < T; ++t) {
      draw_frame(&d.agentview_image[frame * t], s.height, s.width, 0.05 * t, seed, 4);
      draw_frame(&d.robot0_eye_in_hand_image[frame * t], s.height, s.width, 0.2 * t, seed + 1, 2);
    }
  return d;
}

// The i-th of a few tuples, so datasets have several demos per tuple.
inline std::vector<std::string> synthetic_tuple(int i) {
  static const char* objs[] = {"red_cube", "blue_cube"};
  static const char* conts[] = {"bowl", "tray"};
  return {objs[i % 2], conts[(i / 2) % 2], i % 3 ? "left" : "right"};
}

inline DatasetInfo synthetic_info() {
  DatasetInfo info;
  info.env_args = R"({"env_name": "pick_place_press", "type": 4, )"
                  R"("env_kwargs": {"camera_height": 84, "camera_width": 84}})";
  info.key = "demos-test-key";
  info.attributes["planner"] = "ipopt jerk";
  return info;
}

}  // namespace tess::data::testing
