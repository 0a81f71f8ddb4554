// Planned episodes (state only, first try) succeed on every tuple of pick_place_press and of
// two_stage_pick_place over five seeds, at least 99% of them; one test per task and seed so
// ctest can run them side by side. Each prints its measured rate.
#include <gtest/gtest.h>

#include <cstdio>

#include "helpers.hpp"

namespace tess::planner {
namespace {

using test::kButtons;
using test::kObjects;
using test::kReceptacles;

std::vector<sim::Task> ppp_tuples() {
  std::vector<sim::Task> out;
  for (const auto& o : kObjects)
    for (const auto& c : kReceptacles)
      for (const auto& b : kButtons) out.push_back(sim::pick_place_press(o, c, b));
  return out;
}

std::vector<sim::Task> two_stage_tuples() {
  std::vector<sim::Task> out;
  for (const auto& o1 : kObjects)
    for (const auto& c1 : kReceptacles)
      for (const auto& o2 : kObjects)
        for (const auto& c2 : kReceptacles)
          if (o1 != o2 && c1 != c2) out.push_back(sim::two_stage_pick_place(o1, c1, o2, c2));
  return out;
}

std::string name_of(const sim::Task& t) {
  std::string s;
  for (const sim::Stage& st : t) s += sim::describe(st) + " ";
  return s;
}

void expect_sweep_succeeds(const char* task, const std::vector<sim::Task>& tasks, int seed) {
  const sim::SceneSpec spec = sim::default_scene();
  std::string failed;
  int failures = 0;
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    const std::uint64_t s = 100000ull * seed + i;
    const sim::Outcome o = run_planned_episode(spec, s, tasks[i], PlannerSettings{}, {}, nullptr);
    if (!o.success) {
      ++failures;
      failed += name_of(tasks[i]) + "seed " + std::to_string(s) + " -> " +
                sim::describe(o, tasks[i]) + "\n";
    }
  }
  const int n = static_cast<int>(tasks.size());
  std::printf("%s seed %d: %d/%d first-try successes (%.1f%%)\n", task, seed, n - failures, n,
              100.0 * (n - failures) / n);
  EXPECT_LE(failures, n / 100) << failed;
}

class Sweep : public ::testing::TestWithParam<int> {};

TEST_P(Sweep, PickPlacePressEveryTuple) {
  expect_sweep_succeeds("pick_place_press", ppp_tuples(), GetParam());
}

TEST_P(Sweep, TwoStagePickPlaceEveryTuple) {
  const std::vector<sim::Task> tasks = two_stage_tuples();
  ASSERT_EQ(tasks.size(), 144u);
  expect_sweep_succeeds("two_stage_pick_place", tasks, GetParam());
}

INSTANTIATE_TEST_SUITE_P(Seeds, Sweep, ::testing::Values(1, 2, 3, 4, 5));

}  // namespace
}  // namespace tess::planner
