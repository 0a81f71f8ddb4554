// Every stage kind solves to Ipopt success, and the solution itself honours the speed,
// acceleration and yaw-rate limits, the corridor and the exact keep-out volumes; a carried
// object is lifted over a tall obstacle that the straight way would hit.
#include "tess/planner/solve.hpp"

#include <gtest/gtest.h>

#include "helpers.hpp"
#include "tess/sim/rng.hpp"

namespace tess::planner {
namespace {

constexpr double kTol = 1e-3;  // relative slack for Ipopt's constraint tolerance

double norm3(const Knot& a, const Knot& b) {
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                   (a[2] - b[2]) * (a[2] - b[2]));
}

// Checks the limits and the clearances of a solved plan, knot by knot and on the 20 Hz samples.
void expect_honours(const StagePlan& plan, const PlannerSettings& st, const std::string& what) {
  const StageProblem& pb = plan.problem;
  for (std::size_t l = 0; l < pb.legs.size(); ++l) {
    const Leg& leg = pb.legs[l];
    const std::vector<Knot>& q = plan.knots[l];
    const double h = leg.dt;
    for (int d = 0; d < kDims; ++d) {
      EXPECT_EQ(q.front()[d], leg.start[d]) << what;
      EXPECT_EQ(q.back()[d], leg.end[d]) << what;
    }
    for (int k = 0; k + 1 < leg.knots; ++k) {
      EXPECT_LE(norm3(q[k + 1], q[k]), st.max_speed * h * (1 + kTol))
          << what << " leg " << l << " knot " << k;
      EXPECT_LE(std::abs(q[k + 1][3] - q[k][3]), st.max_yaw_rate * h * (1 + kTol)) << what;
    }
    for (int k = 0; k < leg.knots; ++k) {
      const Knot& prev = q[std::max(k - 1, 0)];
      const Knot& next = q[std::min(k + 1, leg.knots - 1)];
      Knot acc;
      for (int d = 0; d < 3; ++d) acc[d] = next[d] - 2 * q[k][d] + prev[d];
      acc[3] = 0;
      EXPECT_LE(norm3(acc, Knot{}), st.max_accel * h * h * (1 + kTol)) << what << " knot " << k;
      const bool corridor = k >= leg.corridor_from;
      for (int d = 0; d < kDims && corridor && k < leg.knots - 1; ++d) {
        const Knot& lo = k == leg.corridor_from ? leg.via_lo : leg.corridor_lo;
        const Knot& hi = k == leg.corridor_from ? leg.via_hi : leg.corridor_hi;
        EXPECT_GE(q[k][d], lo[d] - 1e-6) << what;
        EXPECT_LE(q[k][d], hi[d] + 1e-6) << what;
      }
      if (l != 0 || k == 0 || corridor) continue;
      for (const Keepout& ko : pb.keepouts)
        EXPECT_TRUE(outside(ko, pb.assembly, {q[k][0], q[k][1], q[k][2]}))
            << what << " knot " << k << " at " << q[k][0] << " " << q[k][1] << " " << q[k][2];
    }
  }
  // The 20 Hz samples the tracker follows keep clear between the knots too, until the descent,
  // within 2 mm of the clearance: the cubic between two knots may cut a corner a little.
  // steps[i] is the reference at time (i + 1) * kControlDt.
  const double via_time = pb.legs[0].corridor_from * pb.legs[0].dt;
  for (int i = 0; (i + 1) * kControlDt < via_time; ++i)
    for (Keepout ko : pb.keepouts) {
      ko.a -= 0.002, ko.b -= 0.002, ko.top -= 0.002;
      EXPECT_TRUE(outside(ko, pb.assembly, plan.steps[i].pos))
          << what << " step " << i << " of " << via_time / kControlDt << " at "
          << plan.steps[i].pos[0] << " " << plan.steps[i].pos[1] << " " << plan.steps[i].pos[2]
          << " keep-out at " << ko.cx << " " << ko.cy << " top " << ko.top << " low "
          << pb.assembly.low;
    }
  // They stay within the speed limit too (cubic overshoot).
  for (std::size_t i = 1; i < plan.steps.size(); ++i) {
    const auto& a = plan.steps[i - 1].pos;
    const auto& b = plan.steps[i].pos;
    const double v = std::hypot(b[0] - a[0], b[1] - a[1], b[2] - a[2]) / kControlDt;
    EXPECT_LE(v, 1.1 * st.max_speed) << what << " step " << i;
  }
}

class Solves : public ::testing::TestWithParam<sim::StageKind> {};

TEST_P(Solves, EveryKindSucceedsWithinItsLimits) {
  const PlannerSettings st;
  for (std::uint64_t seed : {21, 22, 23}) {
    const test::StageCase c = test::stage_case(GetParam(), seed);
    sim::Rng rng(seed);
    const StagePlan plan = plan_stage(sim::default_scene(), c.stage, c.obs, st, rng);
    const std::string what = sim::describe(c.stage) + " seed " + std::to_string(seed);
    EXPECT_TRUE(plan.result.ok()) << what << ": " << status_name(plan.result.status);
    EXPECT_EQ(plan.problem.dropped_obstacles, 0) << what;
    EXPECT_GT(plan.result.iterations, 0) << what;
    expect_honours(plan, st, what);
  }
}

INSTANTIATE_TEST_SUITE_P(Kinds, Solves,
                         ::testing::Values(sim::StageKind::pick, sim::StageKind::place,
                                           sim::StageKind::press),
                         [](const auto& info) { return std::string(test::kind_name(info.param)); });

// The milk carried low toward a receptacle with another milk-high object in the way: the path
// must climb over the keep-out that the straight line would cut through.
TEST(Solves, CarriedObjectClimbsOverATallObstacle) {
  const sim::SceneSpec spec = sim::select_scene({"milk", "cube"}, {"plate"}, {});
  sim::World world(spec, 7);
  sim::Observation obs = sim::observe(world, nullptr);
  const sim::ObjectLayout L = sim::object_layout(spec);
  // Eef holding the milk low at (-0.15, 0.0); the cube stacked into a 9 cm tower midway;
  // the plate at (0.15, 0).
  obs.robot0_eef_pos = {-0.15, 0.0, 0.08};
  obs.robot0_eef_quat = {0, 0, 0, 1};
  double* milk = &obs.object[L.object_at(0)];
  milk[0] = -0.15, milk[1] = 0.0, milk[2] = 0.08;
  double* cube = &obs.object[L.object_at(1)];
  cube[0] = 0.0, cube[1] = 0.0, cube[2] = 0.07;
  cube[3] = cube[4] = cube[5] = 0, cube[6] = 1;
  double* plate = &obs.object[L.receptacle_at(0)];
  plate[0] = 0.15, plate[1] = 0.0;
  PlannerSettings st;
  st.approach_height = 0.03;
  sim::Rng rng(1);
  const StagePlan plan = plan_stage(spec, sim::place("milk", "plate"), obs, st, rng);
  ASSERT_TRUE(plan.result.ok()) << status_name(plan.result.status);
  ASSERT_EQ(plan.problem.keepouts.size(), 2u);  // the cube's tower and the plate
  const Keepout& tower = plan.problem.keepouts[0];
  // The straight way at the start's height runs through the tower; the plan goes over it.
  EXPECT_FALSE(outside(tower, plan.problem.assembly, {0.0, 0.0, 0.08}));
  double over = 0;
  for (const Knot& q : plan.knots[0])
    if (std::abs(q[0]) < 0.02) over = std::max(over, q[2]);
  EXPECT_GE(over - plan.problem.assembly.low, tower.top - 1e-6);
  expect_honours(plan, st, "over the tower");
}

}  // namespace
}  // namespace tess::planner
