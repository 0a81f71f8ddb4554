// The Planner controller: plans a stage with Ipopt when it begins, tracks the sampled path
// through OSC_POSE actions (position error plus a little lead, rotation to the planned yaw),
// and re-plans a pick whose object did not come up.
#include "tess/planner/planner.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <stdexcept>

#include "tess/base/eigen.hpp"
#include "tess/planner/stage_plan.hpp"

namespace tess::planner {

namespace {

constexpr double kLead = 0.15;  // fraction of the reference's step added ahead (impedance lag)
constexpr int kRepicks = 2;     // re-plans of a pick whose object stayed down
constexpr double kPi = 3.14159265358979323846;
constexpr std::uint64_t kNoiseStream = 0x6a09e667f3bcc908ull;  // seed offset of the noise stream

}  // namespace

namespace {

// The shortest text that reads back as the same double: exact cache keys, readable numbers.
std::string exact(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

}  // namespace

std::string describe(const PlannerSettings& s) {
  return "knots=" + std::to_string(s.knots) + " max_speed=" + exact(s.max_speed) +
         " max_accel=" + exact(s.max_accel) + " clearance=" + exact(s.clearance) +
         " jitter=" + exact(s.jitter) + " approach_height=" + exact(s.approach_height) +
         " max_yaw_rate=" + exact(s.max_yaw_rate) +
         " max_attempts=" + std::to_string(s.max_attempts) +
         " derivative_test=" + (s.derivative_test ? "1" : "0") + " noise=" + exact(s.noise) +
         " noise_corr=" + exact(s.noise_corr);
}

struct Planner::Impl {
  sim::SceneSpec spec;
  sim::Task task;
  PlannerSettings settings;
  sim::Rng rng;
  sim::ObjectLayout layout;
  std::size_t stage = 0;
  bool active = false;
  StagePlan plan;
  std::size_t cursor = 0;
  std::array<double, 3> previous{};  // the last reference position handed to the tracker
  double grip = -1;
  double pick_z = 0;  // the picked object's height when its stage was planned
  int repicks = 0;
  std::vector<SolveStats> stats;
  // The perturbation has its own stream, so that noise leaves the plans' jitter draws alone.
  sim::Rng noise_rng;
  std::array<double, 3> noise{};
  sim::Action label{};

  Impl(const sim::SceneSpec& s, sim::Task t, const PlannerSettings& st, std::uint64_t seed)
      : spec(s),
        task(std::move(t)),
        settings(st),
        rng(seed),
        layout(sim::object_layout(s)),
        noise_rng(seed ^ kNoiseStream) {
    sim::StageTracker check(spec, task);  // throws naming the stage and the unknown name
    if (settings.knots < 10 || settings.knots > 200)
      throw std::invalid_argument("planner: knots must be in [10, 200], got " +
                                  std::to_string(settings.knots));
    for (double v :
         {settings.max_speed, settings.max_accel, settings.max_yaw_rate, settings.approach_height})
      if (!(v > 0) || !std::isfinite(v))
        throw std::invalid_argument("planner: settings '" + describe(settings) +
                                    "' need positive finite speeds, acceleration and height");
    if (!(settings.noise >= 0 && settings.noise <= 1) ||
        !(settings.noise_corr >= 0 && settings.noise_corr < 1))
      throw std::invalid_argument("planner: settings '" + describe(settings) +
                                  "' need noise in [0, 1] and noise_corr in [0, 1)");
  }

  // A standard normal number by Box-Muller from the noise stream's portable uniforms.
  double normal() {
    const double u = 1.0 - noise_rng.uniform(), v = noise_rng.uniform();
    return std::sqrt(-2.0 * std::log(u)) * std::cos(2.0 * kPi * v);
  }

  // The clean action with the AR(1) perturbation added to its position part.
  sim::Action perturb(const sim::Action& clean) {
    sim::Action a = clean;
    if (settings.noise <= 0) return a;
    const double rho = settings.noise_corr, fresh = std::sqrt(1.0 - rho * rho) * settings.noise;
    for (int k = 0; k < 3; ++k) {
      noise[k] = rho * noise[k] + fresh * normal();
      a[k] = std::clamp(a[k] + noise[k], -1.0, 1.0);
    }
    return a;
  }

  double object_z(const sim::Observation& obs, int o) const {
    return obs.object[layout.object_at(o) + 2];
  }

  // A pick counts as done when its object rose; otherwise it is planned again.
  bool stage_done(const sim::Observation& obs) {
    const sim::Stage& s = task[stage];
    if (s.kind != sim::StageKind::pick || repicks >= kRepicks) return true;
    if (object_z(obs, sim::find_object(spec, s.object)) > pick_z + 0.02) return true;
    ++repicks;
    return false;
  }

  void begin(const sim::Observation& obs) {
    const sim::Stage& s = task[stage];
    if (s.kind == sim::StageKind::pick) pick_z = object_z(obs, sim::find_object(spec, s.object));
    plan = plan_stage(spec, s, obs, settings, rng);
    SolveStats st;
    st.stage = static_cast<int>(stage);
    st.kind = s.kind;
    st.solves = plan.solves;
    st.status = plan.result.status;
    st.iterations = plan.result.iterations;
    st.seconds = plan.total_seconds;
    st.cpu_seconds = plan.total_cpu_seconds;
    stats.push_back(st);
    cursor = 0;
    previous = obs.robot0_eef_pos;
    active = true;
  }

  // The reference for this step, planning the next stage when the current plan ran out.
  const Reference* next(const sim::Observation& obs) {
    for (;;) {
      if (active && cursor < plan.steps.size()) {
        const Reference& r = plan.steps[cursor];
        const bool lit = r.until_lit && obs.object[layout.button_at(plan.problem.button) + 4] > 0.5;
        if (!lit) return &plan.steps[cursor++];
        while (cursor < plan.steps.size() && plan.steps[cursor].until_lit) ++cursor;
        continue;
      }
      if (active) {
        active = false;
        if (stage_done(obs)) {
          ++stage;
          repicks = 0;
        }
      }
      if (stage >= task.size()) return nullptr;
      begin(obs);
    }
  }

  sim::Action track(const sim::Observation& obs, const Reference& r) {
    sim::Action a{};
    const auto& e = obs.robot0_eef_pos;
    for (int k = 0; k < 3; ++k) {
      const double target = r.pos[k] + kLead * (r.pos[k] - previous[k]);
      a[k] = std::clamp((target - e[k]) / sim::kActionMetres, -1.0, 1.0);
    }
    previous = r.pos;
    // Rotation to the planned yaw with the jaws down, as a world-frame axis-angle.
    const auto& q = obs.robot0_eef_quat;
    const Eigen::Quaterniond now(q[3], q[0], q[1], q[2]);
    Eigen::Quaterniond err =
        Eigen::Quaterniond(Eigen::AngleAxisd(r.yaw, Eigen::Vector3d::UnitZ())) * now.conjugate();
    if (err.w() < 0) err.coeffs() = -err.coeffs();
    const Eigen::AngleAxisd aa(err);
    const Eigen::Vector3d rot = aa.angle() * aa.axis() / sim::kActionRadians;
    for (int k = 0; k < 3; ++k) a[3 + k] = std::clamp(rot[k], -1.0, 1.0);
    a[6] = grip = r.grip;
    return a;
  }
};

Planner::Planner(const sim::SceneSpec& spec, sim::Task task, const PlannerSettings& settings,
                 std::uint64_t seed)
    : impl_(std::make_unique<Impl>(spec, std::move(task), settings, seed)) {}
Planner::~Planner() = default;
Planner::Planner(Planner&&) noexcept = default;

sim::Action Planner::act(const sim::Observation& obs) {
  Impl& m = *impl_;
  if (obs.object.size() != static_cast<std::size_t>(m.layout.size()))
    throw std::invalid_argument("planner: object vector has " + std::to_string(obs.object.size()) +
                                " numbers, the scene's layout needs " +
                                std::to_string(m.layout.size()));
  auto check = [](const double* v, std::size_t n, const char* field) {
    for (std::size_t i = 0; i < n; ++i)
      if (!std::isfinite(v[i]))
        throw std::invalid_argument(std::string("planner: observation ") + field + "[" +
                                    std::to_string(i) + "] is not finite");
  };
  check(obs.robot0_eef_pos.data(), 3, "robot0_eef_pos");
  check(obs.robot0_eef_quat.data(), 4, "robot0_eef_quat");
  check(obs.object.data(), obs.object.size(), "object");
  const Reference* r = m.next(obs);
  // Done: hold still with the grip as it was.
  m.label = r ? m.track(obs, *r) : sim::Action{0, 0, 0, 0, 0, 0, m.grip};
  return r ? m.perturb(m.label) : m.label;
}

const sim::Action& Planner::label() const { return impl_->label; }

const std::vector<SolveStats>& Planner::stats() const { return impl_->stats; }
bool Planner::finished() const { return impl_->stage >= impl_->task.size(); }

}  // namespace tess::planner
