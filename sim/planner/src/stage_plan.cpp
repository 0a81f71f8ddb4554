// Stage waypoints (the grasp, release and press heights the scripted oracle showed to work with
// this physics), leg timing from distance and the per-demo speed, the initial path lifted over
// the keep-outs, the solve with lengthened legs on failure, and the 20 Hz references.
#include "tess/planner/stage_plan.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "tess/sim/layout.hpp"
#include "tess/sim/predicates.hpp"

namespace tess::planner {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTop = 0.32;        // m, highest eef knot
constexpr double kEdge = 0.04;       // m, knots stay this far inside the table's edges
constexpr double kCorridor = 0.002;  // m, horizontal play of a vertical descent or ascent
constexpr double kYawPlay = 0.01;    // rad, yaw play in a descent or ascent
constexpr double kSlack = 1.35;      // legs grow by this when a solve fails
constexpr int kSolves = 3;

// The stage problem's tolerances and margins.
constexpr double kTimeMargin = 1.05;       // factor on a leg's profile time
constexpr double kMinLegTime = 0.2;        // s, shortest leg
constexpr double kTimingAccelShare = 0.7;  // of max_accel, the acceleration legs are timed with
constexpr double kTimingYawShare = 0.7;    // of max_yaw_rate, the yaw rate legs are timed with
constexpr double kYawSettle = 0.2;         // s, added to the time a yaw turn needs
constexpr double kNearPath = 0.03;         // m, keep-outs this near the straight way count
constexpr double kOverKeepout = 0.003;     // m, the approach point above a keep-out's safe height
constexpr double kBelowTop = 0.01;         // m, the approach point at most this below kTop
constexpr double kGuessMargin = 0.1;       // safe_height margin (log clearance) of the guess
constexpr double kGuessLift = 0.005;       // m, the guess above that safe height
constexpr double kViaBelow = 0.004;        // m, the descent may start this below the approach
constexpr double kViaAbove = 0.01;         // m, or this above it
constexpr double kBelowTarget = 0.002;     // m, the corridors reach this below the target
constexpr double kAboveLow = 0.004;        // m, knots stay this above the assembly's low point
constexpr double kYawBox = 0.5;            // rad, yaw bounds beyond the start's and the goal's
constexpr double kAboveRetreat = 0.005;    // m, the ascent corridor reaches this above the retreat
constexpr int kMinKnots = 10, kMinApproachKnots = 6, kMinRetreatKnots = 4;

struct Waypoints {
  Knot approach{}, target{}, retreat{};
  Assembly assembly;
  std::vector<int> skip;  // objects that are not obstacles (the one picked or carried)
};

// The yaw among yaw + k * period nearest to `near`.
double nearest(double yaw, double period, double near) {
  return yaw + period * std::round((near - yaw) / period);
}

// Time to cover d at cruise speed v with the smooth profile's gentler acceleration a.
double duration(double d, double v, double a) {
  const double t = d < v * v / a ? 2 * std::sqrt(d / a) : d / v + v / a;
  return std::max(kTimeMargin * t, kMinLegTime);
}

int resolve(int index, const std::string& name, const char* kind, const sim::Stage& s) {
  if (index < 0)
    throw std::invalid_argument("planner: " + sim::describe(s) + ": unknown " + kind + " '" + name +
                                "'");
  return index;
}

Waypoints pick_waypoints(const sim::SceneSpec& spec, const sim::Stage& s,
                         const sim::Observation& obs, const PlannerSettings& st, sim::Rng& rng,
                         StageProblem& pb) {
  const int o = resolve(sim::find_object(spec, s.object), s.object, "object", s);
  const sim::ObjectLayout L = sim::object_layout(spec);
  const double* p = &obs.object[L.object_at(o)];
  const sim::ObjectSpec& os = spec.objects[o];
  const double now = yaw_of(obs.robot0_eef_quat.data());
  // Jaws across a face of a shape symmetric under quarter turns; any yaw for a cylinder.
  const double yaw = os.shape == sim::ObjectShape::cylinder ? rng.uniform(-0.15, 0.15)
                                                            : nearest(yaw_of(p + 3), kPi / 2, now);
  const double j = 0.5 * st.jitter;
  Waypoints w;
  w.target = {p[0] + rng.uniform(-j, j), p[1] + rng.uniform(-j, j),
              std::max(p[2], kPadHalf + 0.0025) + rng.uniform(0, 0.003), yaw};
  w.approach = w.target;
  w.approach[2] += st.approach_height * rng.uniform(0.75, 1.25);
  w.retreat = w.target;
  w.retreat[2] += rng.uniform(0.06, 0.09);
  w.skip = {o};
  pb.grip_before = -1;
  pb.grip_after = 1;
  pb.dwell = 5 + static_cast<int>(rng.below(3));
  return w;
}

Waypoints place_waypoints(const sim::SceneSpec& spec, const sim::Stage& s,
                          const sim::Observation& obs, const PlannerSettings& st, sim::Rng& rng,
                          StageProblem& pb) {
  const int o = resolve(sim::find_object(spec, s.object), s.object, "object", s);
  const int r = resolve(sim::find_receptacle(spec, s.receptacle), s.receptacle, "receptacle", s);
  const sim::ObjectLayout L = sim::object_layout(spec);
  const double* p = &obs.object[L.object_at(o)];
  const double* rp = &obs.object[L.receptacle_at(r)];
  const sim::ObjectSpec& os = spec.objects[o];
  const sim::ReceptacleSpec& rs = spec.receptacles[r];
  const auto& e = obs.robot0_eef_pos;
  Waypoints w;
  // The carried object hangs below the pads by however it was actually grasped.
  w.assembly.radius = std::max(0.03, horizontal_radius(os));
  const bool held = std::hypot(p[0] - e[0], p[1] - e[1]) < 0.05 && std::abs(p[2] - e[2]) < 0.08;
  w.assembly.low = held ? std::max(kPadHalf, e[2] - (p[2] - 0.5 * os.size[2])) : kPadHalf;
  // Release low in the receptacle but with the pads above its rim.
  const double floor = rs.shape == sim::ReceptacleShape::plate ? rs.height : rs.wall;
  const double release = std::max(floor + 0.5 * os.size[2] + 0.015, rs.height + kPadHalf + 0.008);
  const double j = 0.5 * st.jitter;
  w.target = {rp[0] + rng.uniform(-j, j), rp[1] + rng.uniform(-j, j),
              release + rng.uniform(0, 0.008),
              yaw_of(obs.robot0_eef_quat.data()) + rng.uniform(-0.1, 0.1)};
  w.approach = w.target;
  w.approach[2] += st.approach_height * rng.uniform(0.75, 1.25);
  // Retreat clear of the receptacle for the next stage and far enough for the release to count.
  const Assembly open;
  const Keepout rk = keepouts(spec, obs, {}, open, st.clearance)[L.objects + r];
  w.retreat = w.target;
  w.retreat[2] =
      std::max({w.target[2] + rng.uniform(0.06, 0.09), enclose(rk, open).top + open.low + 0.008,
                floor + 0.5 * os.size[2] + sim::kAwayDistance + 0.01});
  w.skip = {o};
  pb.grip_before = 1;
  pb.grip_after = -1;
  pb.dwell = 4 + static_cast<int>(rng.below(3));
  return w;
}

Waypoints press_waypoints(const sim::SceneSpec& spec, const sim::Stage& s,
                          const sim::Observation& obs, const PlannerSettings& st, sim::Rng& rng,
                          StageProblem& pb) {
  const int b = resolve(sim::find_button(spec, s.button), s.button, "button", s);
  const double* bp = &obs.object[sim::object_layout(spec).button_at(b)];
  Waypoints w;
  w.assembly.radius = 0.02;  // closed fingers
  // The pads 1 cm below the cap's top: the impedance then pushes it past the latch.
  w.target = {bp[0] + rng.uniform(-0.004, 0.004), bp[1] + rng.uniform(-0.004, 0.004),
              sim::kPanelTop + 0.01 + kPadHalf - rng.uniform(0, 0.004), rng.uniform(-0.1, 0.1)};
  w.approach = w.target;
  w.approach[2] += st.approach_height * rng.uniform(0.75, 1.25);
  w.retreat = w.target;
  w.retreat[2] += rng.uniform(0.06, 0.09);
  pb.grip_before = pb.grip_after = 1;
  pb.dwell = 12;
  pb.dwell_until_lit = true;
  pb.button = b;
  return w;
}

Knot lerp(const Knot& a, const Knot& b, double s) {
  Knot k;
  for (int d = 0; d < kDims; ++d) k[d] = a[d] + s * (b[d] - a[d]);
  return k;
}

double smooth(double s) { return s * s * (3 - 2 * s); }

int steps_of(double seconds) {
  return std::max(2, static_cast<int>(std::ceil(seconds / kControlDt)));
}

}  // namespace

StageProblem stage_problem(const sim::SceneSpec& spec, const sim::Stage& stage,
                           const sim::Observation& obs, const PlannerSettings& st, sim::Rng& rng) {
  if (obs.object.size() != static_cast<std::size_t>(sim::object_layout(spec).size()))
    throw std::invalid_argument("planner: " + sim::describe(stage) + ": object vector has " +
                                std::to_string(obs.object.size()) +
                                " numbers, the scene's layout needs " +
                                std::to_string(sim::object_layout(spec).size()));
  StageProblem pb;
  pb.kind = stage.kind;
  pb.limits.max_speed = st.max_speed;
  pb.limits.max_accel = st.max_accel;
  pb.limits.max_yaw_rate = st.max_yaw_rate;
  Waypoints w = stage.kind == sim::StageKind::pick ? pick_waypoints(spec, stage, obs, st, rng, pb)
                : stage.kind == sim::StageKind::place
                    ? place_waypoints(spec, stage, obs, st, rng, pb)
                    : press_waypoints(spec, stage, obs, st, rng, pb);
  pb.assembly = w.assembly;
  const double speed = st.max_speed * rng.uniform(0.85, 1.0),
               accel = kTimingAccelShare * st.max_accel;
  const auto& e = obs.robot0_eef_pos;
  const Knot start{e[0], e[1], e[2],
                   nearest(yaw_of(obs.robot0_eef_quat.data()), 2 * kPi, w.target[3])};

  // Keep-outs near the straight way there; the approach point is raised above all of them.
  std::vector<Obstacle> obstacles;
  const double ax = w.approach[0] - start[0], ay = w.approach[1] - start[1];
  for (const Keepout& k : keepouts(spec, obs, w.skip, w.assembly, st.clearance)) {
    const Obstacle o = enclose(k, w.assembly);
    const double len2 = ax * ax + ay * ay;
    const double s =
        len2 > 0 ? std::clamp(((k.cx - start[0]) * ax + (k.cy - start[1]) * ay) / len2, 0.0, 1.0)
                 : 0;
    const double reach = k.round ? o.a : std::hypot(o.a, o.b);
    if (std::hypot(start[0] + s * ax - k.cx, start[1] + s * ay - k.cy) > reach + kNearPath)
      continue;
    if (clearance(o, {start[0], start[1], start[2]}) < 0) {
      ++pb.dropped_obstacles;
      continue;
    }
    w.approach[2] =
        std::max(w.approach[2], safe_height(o, w.approach[0], w.approach[1]) + kOverKeepout);
    pb.keepouts.push_back(k);
    obstacles.push_back(o);
  }
  w.approach[2] = std::min(w.approach[2], kTop - kBelowTop);

  // Timing: the way over the keep-outs, then the slower vertical descent; the retreat.
  std::vector<Knot> line(9);
  double peak = std::max(start[2], w.approach[2]);
  for (int i = 0; i < 9; ++i) {
    line[i] = lerp(start, w.approach, i / 8.0);
    for (const Obstacle& o : obstacles)
      peak = std::max(peak, safe_height(o, line[i][0], line[i][1], kGuessMargin) + kGuessLift);
  }
  const double d_sa = std::hypot(ax, ay) + (peak - start[2]) + (peak - w.approach[2]);
  const double t_sa =
      std::max(duration(d_sa, speed, accel),
               std::abs(w.target[3] - start[3]) / (kTimingYawShare * st.max_yaw_rate) + kYawSettle);
  const double t_ag = duration(w.approach[2] - w.target[2], speed, accel);
  const double t_gr = duration(w.retreat[2] - w.target[2], speed, accel);
  const int m0 = steps_of(t_sa + t_ag), m1 = steps_of(t_gr);
  const int total = std::max(st.knots, kMinKnots);
  const int n0 = std::clamp(static_cast<int>(std::lround(total * double(m0) / (m0 + m1))),
                            kMinApproachKnots, m0 + 1);
  const int n1 = std::clamp(total - n0, kMinRetreatKnots, m1 + 1);
  const int via =
      std::clamp(static_cast<int>(std::lround((n0 - 1) * t_sa / (t_sa + t_ag))), 1, n0 - 2);

  const double th = spec.table_half - kEdge;
  Leg a;
  a.knots = n0;
  a.dt = m0 * kControlDt / (n0 - 1);
  a.start = start;
  a.end = w.target;
  a.corridor_from = via;
  const double g = w.target[3];
  a.via_lo = {w.target[0] - kCorridor, w.target[1] - kCorridor, w.approach[2] - kViaBelow,
              g - kYawPlay};
  a.via_hi = {w.target[0] + kCorridor, w.target[1] + kCorridor, w.approach[2] + kViaAbove,
              g + kYawPlay};
  a.corridor_lo = {a.via_lo[0], a.via_lo[1], w.target[2] - kBelowTarget, a.via_lo[3]};
  a.corridor_hi = a.via_hi;
  a.lo = {-th, -th, w.assembly.low + kAboveLow, std::min(start[3], g) - kYawBox};
  a.hi = {th, th, kTop, std::max(start[3], g) + kYawBox};
  a.obstacles = obstacles;
  for (int k = 0; k < n0; ++k) {
    Knot q = k <= via ? lerp(start, w.approach, smooth(double(k) / via))
                      : lerp(w.approach, w.target, smooth(double(k - via) / (n0 - 1 - via)));
    if (k > 0 && k < via) {
      for (const Obstacle& o : obstacles)
        q[2] = std::max(q[2], safe_height(o, q[0], q[1], kGuessMargin) + kGuessLift);
      q[2] = std::min(q[2], kTop);
    }
    if (k >= via) q[3] = g;
    a.guess.push_back(q);
  }
  Leg r;
  r.knots = n1;
  r.dt = m1 * kControlDt / (n1 - 1);
  r.start = w.target;
  r.end = w.retreat;
  r.corridor_from = 1;
  r.corridor_lo = {w.target[0] - kCorridor, w.target[1] - kCorridor, w.target[2] - kBelowTarget,
                   g - kYawPlay};
  r.corridor_hi = {w.target[0] + kCorridor, w.target[1] + kCorridor, w.retreat[2] + kAboveRetreat,
                   g + kYawPlay};
  r.via_lo = r.lo = r.corridor_lo;
  r.via_hi = r.hi = r.corridor_hi;
  for (int k = 0; k < n1; ++k)
    r.guess.push_back(lerp(w.target, w.retreat, smooth(double(k) / (n1 - 1))));
  pb.legs = {a, r};
  pb.steps = {m0, m1};
  return pb;
}

Knot sample(const std::vector<Knot>& q, double dt, double t) {
  const int n = static_cast<int>(q.size());
  const double u_all = std::clamp(t / dt, 0.0, double(n - 1));
  const int k = std::min(static_cast<int>(u_all), n - 2);
  const double u = u_all - k;
  const Knot& q0 = q[std::max(k - 1, 0)];
  const Knot& q3 = q[std::min(k + 2, n - 1)];
  const double h00 = 2 * u * u * u - 3 * u * u + 1, h10 = u * u * u - 2 * u * u + u;
  const double h01 = -2 * u * u * u + 3 * u * u, h11 = u * u * u - u * u;
  Knot out;
  for (int d = 0; d < kDims; ++d) {
    const double m0 = 0.5 * (q[k + 1][d] - q0[d]), m1 = 0.5 * (q3[d] - q[k][d]);
    out[d] = h00 * q[k][d] + h10 * m0 + h01 * q[k + 1][d] + h11 * m1;
  }
  return out;
}

StagePlan plan_stage(const sim::SceneSpec& spec, const sim::Stage& stage,
                     const sim::Observation& obs, const PlannerSettings& st, sim::Rng& rng) {
  StagePlan plan;
  plan.problem = stage_problem(spec, stage, obs, st, rng);
  StageProblem& pb = plan.problem;
  SolveOptions opt;
  opt.derivative_test = st.derivative_test;
  for (int attempt = 0; attempt < kSolves; ++attempt) {
    const PathNlp nlp(pb.legs, pb.limits);
    plan.result = solve(nlp, opt);
    ++plan.solves;
    plan.total_seconds += plan.result.seconds;
    plan.total_cpu_seconds += plan.result.cpu_seconds;
    plan.knots = nlp.knots(plan.result.x.data());
    if (plan.result.ok()) break;
    for (std::size_t l = 0; l < pb.legs.size(); ++l) {
      pb.steps[l] = static_cast<int>(std::ceil(pb.steps[l] * kSlack));
      pb.legs[l].dt = pb.steps[l] * kControlDt / (pb.legs[l].knots - 1);
    }
  }
  for (double v : plan.result.x)
    if (!std::isfinite(v))
      throw std::runtime_error("planner: " + sim::describe(stage) +
                               ": Ipopt returned a non-finite path (" +
                               status_name(plan.result.status) + ")");
  auto emit = [&plan](const Knot& q, double grip, bool until_lit) {
    plan.steps.push_back({{q[0], q[1], q[2]}, q[3], grip, until_lit});
  };
  for (int i = 1; i <= pb.steps[0]; ++i)
    emit(sample(plan.knots[0], pb.legs[0].dt, i * kControlDt), pb.grip_before, false);
  for (int i = 0; i < pb.dwell; ++i) emit(plan.knots[0].back(), pb.grip_after, pb.dwell_until_lit);
  for (int i = 1; i <= pb.steps[1]; ++i)
    emit(sample(plan.knots[1], pb.legs[1].dt, i * kControlDt), pb.grip_after, false);
  return plan;
}

}  // namespace tess::planner
