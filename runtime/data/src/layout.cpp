// The layout table, demo naming and the seeded train / valid split.
#include "layout.hpp"

#include <algorithm>
#include <random>

namespace tess::data {

const std::vector<Field>& fields() {
  using R = DemoRecord;
  static const std::vector<Field> table = {
      {"actions", Dtype::float32, Width::fixed, kActionDim, &R::actions},
      {"rewards", Dtype::float64, Width::none, 0, &R::rewards},
      // robomimic stores int(done) arrays, int64; 0 / 1 bytes in memory
      {"dones", Dtype::int64, Width::none, 0, &R::dones},
      {"states", Dtype::float64, Width::state, 0, &R::states},
      {"obs/agentview_image", Dtype::uint8, Width::image, 0, &R::agentview_image},
      {"obs/robot0_eye_in_hand_image", Dtype::uint8, Width::image, 0, &R::robot0_eye_in_hand_image},
      {"obs/robot0_eef_pos", Dtype::float64, Width::fixed, 3, &R::robot0_eef_pos},
      {"obs/robot0_eef_quat", Dtype::float64, Width::fixed, 4, &R::robot0_eef_quat},
      {"obs/robot0_gripper_qpos", Dtype::float64, Width::fixed, 2, &R::robot0_gripper_qpos},
      {"obs/object", Dtype::float64, Width::object, 0, &R::object},
  };
  return table;
}

std::vector<hsize_t> expected_shape(const Field& f, hsize_t steps, const Dims& d) {
  switch (f.width) {
    case Width::none:
      return {steps};
    case Width::fixed:
      return {steps, static_cast<hsize_t>(f.columns)};
    case Width::state:
      return {steps, static_cast<hsize_t>(d.state)};
    case Width::object:
      return {steps, static_cast<hsize_t>(d.object)};
    case Width::image:
      return {steps, static_cast<hsize_t>(d.height), static_cast<hsize_t>(d.width), 3};
  }
  return {};
}

std::string demo_name(int index) { return "demo_" + std::to_string(index); }

long parse_demo_name(const std::string& name) {
  const std::string prefix = "demo_";
  if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0) return -1;
  const std::string digits = name.substr(prefix.size());
  if (digits.size() > 9 || (digits.size() > 1 && digits[0] == '0')) return -1;
  if (!std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; }))
    return -1;
  return std::stol(digits);
}

Split split_demos(int n, double valid_fraction, std::uint64_t seed) {
  // Fisher-Yates on raw mt19937_64 bits with rejection: std::shuffle's output differs between
  // standard libraries, this does not.
  std::vector<int> order(n);
  for (int i = 0; i < n; ++i) order[i] = i;
  std::mt19937_64 engine(seed);
  for (int i = n - 1; i > 0; --i) {
    const std::uint64_t range = static_cast<std::uint64_t>(i) + 1;
    const std::uint64_t limit = UINT64_MAX - UINT64_MAX % range;
    std::uint64_t r;
    do r = engine();
    while (r >= limit);
    std::swap(order[i], order[static_cast<int>(r % range)]);
  }
  const int n_valid = static_cast<int>(valid_fraction * n);
  Split s;
  s.valid.assign(order.begin(), order.begin() + n_valid);
  s.train.assign(order.begin() + n_valid, order.end());
  std::sort(s.valid.begin(), s.valid.end());
  std::sort(s.train.begin(), s.train.end());
  return s;
}

}  // namespace tess::data
