// Recorded demos: the same seed gives the same bits, replay reproduces states and outcome,
// actions stay in [-1, 1], seeds differ, failures are retried from fresh sub-seeds and counted,
// rendered demos carry both cameras, and bad input is named.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "helpers.hpp"
#include "tess/sim/renderer.hpp"

namespace tess::planner {
namespace {

const sim::Task kTask = sim::pick_place_press("milk", "mug", "blue");

void expect_same(const Recording& a, const Recording& b) {
  ASSERT_EQ(a.actions.size(), b.actions.size());
  EXPECT_TRUE(test::same_actions(a.actions, b.actions));
  ASSERT_EQ(a.states.size(), b.states.size());
  for (std::size_t t = 0; t < a.states.size(); ++t)
    ASSERT_TRUE(test::same_bits(a.states[t], b.states[t])) << "state " << t;
  ASSERT_EQ(a.observations.size(), b.observations.size());
  for (std::size_t t = 0; t < a.observations.size(); ++t)
    ASSERT_TRUE(test::same_bits(a.observations[t].object, b.observations[t].object)) << "obs " << t;
  EXPECT_EQ(a.outcome.success, b.outcome.success);
  EXPECT_EQ(a.outcome.steps, b.outcome.steps);
  EXPECT_EQ(a.outcome.reached, b.outcome.reached);
}

TEST(Demo, SameSeedSameRecordingAndReplayReproducesIt) {
  const sim::SceneSpec spec = sim::default_scene();
  const PlannedDemo a = plan_demo(spec, kTask, 77, {}, {}, nullptr);
  const PlannedDemo b = plan_demo(spec, kTask, 77, {}, {}, nullptr);
  ASSERT_TRUE(a.recording.outcome.success);
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.attempts, b.attempts);
  expect_same(a.recording, b.recording);
  const Recording r = replay(spec, a.seed, kTask, a.recording.actions);
  expect_same(a.recording, r);
  // States are the world before every action: eef, quat, gripper, then the object vector.
  EXPECT_EQ(a.recording.states.size(), a.recording.actions.size());
  EXPECT_EQ(a.recording.states[0].size(), 9u + a.recording.observations[0].object.size());
  EXPECT_EQ(a.stats.size(), 3u);
}

TEST(Demo, ActionsStayInRangeAndSeedsDiffer) {
  const sim::SceneSpec spec = sim::default_scene();
  const PlannedDemo a = plan_demo(spec, kTask, 5, {}, {}, nullptr);
  const PlannedDemo b = plan_demo(spec, kTask, 6, {}, {}, nullptr);
  for (const PlannedDemo* d : {&a, &b})
    for (const sim::Action& act : d->recording.actions)
      for (double v : act) {
        ASSERT_GE(v, -1.0);
        ASSERT_LE(v, 1.0);
      }
  EXPECT_FALSE(test::same_actions(a.recording.actions, b.recording.actions));
  EXPECT_FALSE(test::same_bits(a.recording.states[0], b.recording.states[0]));
  EXPECT_NE(a.recording.outcome.steps, 0);
}

TEST(Demo, JitterChangesThePathForTheSameLayout) {
  const sim::SceneSpec spec = sim::default_scene();
  std::vector<std::vector<sim::Action>> runs;
  for (std::uint64_t jitter_seed : {1, 2}) {
    sim::World world(spec, 9);
    Planner p(spec, kTask, {}, jitter_seed);
    std::vector<sim::Action> acts;
    sim::run_episode(world, kTask, [&](const sim::Observation& ob) {
      acts.push_back(p.act(ob));
      return acts.back();
    });
    runs.push_back(acts);
  }
  EXPECT_FALSE(test::same_actions(runs[0], runs[1]));
}

// A horizon between the lengths of attempts 0 and 1 makes the first time out and the second
// succeed; with a horizon too short for any, every attempt fails and the error names them.
TEST(Demo, FailedAttemptsAreRetriedFromSubSeedsAndCounted) {
  const sim::SceneSpec spec = sim::default_scene();
  const sim::Task task = {sim::pick("cube")};
  for (std::uint64_t seed = 1; seed < 40; ++seed) {
    const int l0 = run_planned_episode(spec, attempt_seed(seed, 0), task, {}, {}, nullptr).steps;
    const int l1 = run_planned_episode(spec, attempt_seed(seed, 1), task, {}, {}, nullptr).steps;
    if (l1 >= l0) continue;
    sim::EpisodeOptions opt;
    opt.horizon = l1;
    const PlannedDemo d = plan_demo(spec, task, seed, {}, opt, nullptr);
    EXPECT_EQ(d.attempts, 2);
    EXPECT_EQ(d.seed, attempt_seed(seed, 1));
    EXPECT_NE(d.seed, seed);
    EXPECT_TRUE(d.recording.outcome.success);
    return;
  }
  FAIL() << "no seed whose second attempt is shorter than its first";
}

TEST(Demo, AllAttemptsFailingThrowsNamingTaskAndSeeds) {
  sim::EpisodeOptions opt;
  opt.horizon = 3;
  PlannerSettings st;
  st.max_attempts = 2;
  try {
    plan_demo(sim::default_scene(), kTask, 12, st, opt, nullptr);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("place(milk, mug)"), std::string::npos) << m;
    EXPECT_NE(m.find("all 2 planned episodes failed"), std::string::npos) << m;
    EXPECT_NE(m.find(std::to_string(attempt_seed(12, 1))), std::string::npos) << m;
  }
}

TEST(Demo, RenderedDemoHasBothCamerasAndVideoIsWritten) {
  const sim::SceneSpec spec = sim::default_scene();
  sim::Renderer renderer(256, 256);
  sim::EpisodeOptions opt;
  opt.render = true;
  const PlannedDemo d = plan_demo(spec, {sim::pick("cylinder")}, 3, {}, opt, &renderer);
  for (const sim::Observation& o : d.recording.observations) {
    ASSERT_EQ(o.agentview_image.data.size(), 84u * 84 * 3);
    ASSERT_EQ(o.robot0_eye_in_hand_image.data.size(), 84u * 84 * 3);
  }
  namespace fs = std::filesystem;
  const fs::path video =
      fs::temp_directory_path() / ("tess_planner_" + std::to_string(::getpid()) + ".mp4");
  sim::EpisodeOptions vo;
  vo.video_path = video.string();
  const sim::Outcome o = run_planned_episode(spec, 3, {sim::pick("cylinder")}, {}, vo, &renderer);
  EXPECT_TRUE(o.success);
  EXPECT_GT(fs::file_size(video), 1000u);
  fs::remove(video);
}

TEST(Demo, BadInputIsNamed) {
  const sim::SceneSpec spec = sim::default_scene();
  try {
    Planner p(spec, {sim::pick("teapot")}, {}, 1);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("teapot"), std::string::npos) << e.what();
  }
  Planner p(spec, kTask, {}, 1);
  sim::World small(sim::select_scene({"cube"}, {"bin"}, {"red"}), 1);
  EXPECT_THROW(p.act(sim::observe(small, nullptr)), std::invalid_argument);
  PlannerSettings st;
  st.max_speed = -1;
  EXPECT_THROW(Planner(spec, kTask, st, 1), std::invalid_argument);
  EXPECT_THROW(replay(spec, 1, kTask, {}), std::invalid_argument);
  sim::World world(spec, 1);
  sim::Observation bad = sim::observe(world, nullptr);
  bad.object[9] = std::nan("");
  try {
    Planner(spec, kTask, {}, 1).act(bad);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("object[9] is not finite"), std::string::npos) << e.what();
  }
}

TEST(Demo, NoisyDemoIsSeededReplaysExactlyAndLabelsTheTrackersActions) {
  const sim::SceneSpec spec = sim::default_scene();
  const sim::Task task = {sim::pick("cube"), sim::place("cube", "bin")};
  PlannerSettings st;
  st.noise = 0.1;
  st.noise_corr = 0.5;
  const PlannedDemo a = plan_demo(spec, task, 31, st, {}, nullptr);
  const PlannedDemo b = plan_demo(spec, task, 31, st, {}, nullptr);
  ASSERT_TRUE(a.recording.outcome.success);
  expect_same(a.recording, b.recording);
  expect_same(a.recording, replay(spec, a.seed, task, a.recording.actions));
  ASSERT_EQ(a.recording.labels.size(), a.recording.actions.size());
  // The perturbation moves the position part only; the labels are what the tracker asked for.
  int differ = 0;
  for (std::size_t t = 0; t < a.recording.actions.size(); ++t) {
    for (int k = 3; k < 7; ++k) EXPECT_EQ(a.recording.actions[t][k], a.recording.labels[t][k]) << t;
    differ += a.recording.actions[t][0] != a.recording.labels[t][0];
  }
  EXPECT_GT(differ, static_cast<int>(a.recording.actions.size()) / 2);
  const PlannedDemo clean = plan_demo(spec, task, 31, {}, {}, nullptr);
  EXPECT_TRUE(test::same_actions(clean.recording.actions, clean.recording.labels));
  EXPECT_FALSE(test::same_actions(clean.recording.actions, a.recording.actions));
  st.noise = 1.5;
  EXPECT_THROW(Planner(spec, task, st, 1), std::invalid_argument);
}

TEST(Demo, DescribeNamesEverySetting) {
  const std::string d = describe(PlannerSettings{});
  for (const char* key :
       {"knots=24", "max_speed=0.4 ", "max_accel=2.5 ", "clearance=", "jitter=", "approach_height=",
        "max_yaw_rate=", "max_attempts=5", "derivative_test=0", "noise=0 ", "noise_corr=0"})
    EXPECT_NE(d.find(key), std::string::npos) << d;
  PlannerSettings other;
  other.jitter = 0.02;
  EXPECT_NE(describe(other), d);
}

}  // namespace
}  // namespace tess::planner
