// Building a World and stepping it: impedance control of the hand, finger and button motors,
// contacts, dWorldStep, and the NaN/Inf check that names the body.
#include "tess/sim/world.hpp"

#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <mutex>

#include "world_impl.hpp"

namespace tess::sim {

namespace {

// Hand impedance (critically damped for the 1.1 kg gripper) and finger and button motors.
constexpr double kKp = 4000, kKd = 130, kKr = 10, kDr = 0.28;
constexpr double kFingerSpeed = 0.2, kFingerCoupling = 10;  // m/s, 1/s
constexpr double kCentreK = 2000, kCentreD = 20;            // N/m, N s/m
constexpr double kButtonReturn = 30;                        // 1/s toward the rest position
constexpr double kLatchTravel = -0.006;                     // m

// ODE's Dantzig LCP solver reports "LCP internal error, s <= 0" when a contact system is
// degenerate (a hand pressing into a resting object at an odd angle) and recovers on its own;
// those go unprinted. Other messages keep ODE's meaning, on stderr with a prefix.
void ode_message(int errnum, const char* msg, va_list ap) {
  if (errnum == d_ERR_LCP) return;
  std::fprintf(stderr, "ODE message %d: ", errnum);
  std::vfprintf(stderr, msg, ap);
  std::fprintf(stderr, "\n");
}

void init_ode() {
  static std::once_flag once;
  std::call_once(once, [] {
    dInitODE2(0);
    dSetMessageHandler(&ode_message);
  });
  dAllocateODEDataForThread(dAllocateMaskAll);
}

// Contacts between two geoms: friction and softness that hold a grasp under dWorldStep.
void near_callback(void* data, dGeomID a, dGeomID b) {
  if (dGeomIsSpace(a) || dGeomIsSpace(b)) {  // a space against a geom or space: recurse
    dSpaceCollide2(a, b, data, &near_callback);
    return;
  }
  auto* w = static_cast<World::Impl*>(data);
  dBodyID ba = dGeomGetBody(a), bb = dGeomGetBody(b);
  if (ba && bb && dAreConnected(ba, bb)) return;
  // A resting (auto-disabled) body stays put against fixed geoms and other resting bodies; a
  // contact with a moving body re-enables it for the next step.
  const bool still_a = !ba || !dBodyIsEnabled(ba), still_b = !bb || !dBodyIsEnabled(bb);
  if (still_a && still_b) return;
  const long ta = reinterpret_cast<long>(dGeomGetData(a)),
             tb = reinterpret_cast<long>(dGeomGetData(b));
  // Three points already hold a finger pad flat against a face; a fourth only adds LCP rows.
  const bool finger_pair = ta / kTagBase == static_cast<long>(Part::finger) ||
                           tb / kTagBase == static_cast<long>(Part::finger);
  constexpr int kMax = 4;
  dContact c[kMax];
  const int n = dCollide(a, b, finger_pair ? 3 : kMax, &c[0].geom, sizeof(dContact));
  if (n == 0) return;
  for (auto [f, o] : {std::pair{ta, tb}, std::pair{tb, ta}})
    if (f / kTagBase == static_cast<long>(Part::finger) &&
        o / kTagBase == static_cast<long>(Part::object))
      w->touch[o % kTagBase][f % kTagBase] = 1;
  for (int i = 0; i < n; ++i) {
    c[i].surface.mode = dContactApprox1 | dContactSoftERP | dContactSoftCFM;
    c[i].surface.mu = 1.0;
    c[i].surface.soft_erp = 0.2;
    c[i].surface.soft_cfm = 1e-5;
    dJointAttach(dJointCreateContact(w->world, w->contacts, &c[i]), ba, bb);
  }
}

}  // namespace

void check_action(const Action& a) {
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!std::isfinite(a[i]))
      throw std::invalid_argument("action[" + std::to_string(i) + "] is not finite");
    if (a[i] < -1 || a[i] > 1)
      throw std::invalid_argument("action[" + std::to_string(i) + "] = " + std::to_string(a[i]) +
                                  " is outside [-1, 1]");
  }
}

World::Impl::Impl(const SceneSpec& s, std::uint64_t sd) : spec(s), seed(sd) {
  validate(spec);
  init_ode();
  dRandSetSeed(static_cast<unsigned long>(seed));
  layout = sample_layout(spec, seed);
  world = dWorldCreate();
  dWorldSetGravity(world, 0, 0, -9.81);
  dWorldSetERP(world, 0.2);
  dWorldSetCFM(world, 1e-5);
  dWorldSetContactSurfaceLayer(world, 0.001);
  dWorldSetContactMaxCorrectingVel(world, 1.0);
  space = dSimpleSpaceCreate(nullptr);
  fixed_space = dSimpleSpaceCreate(space);
  moving_space = dSimpleSpaceCreate(space);
  contacts = dJointGroupCreate(0);
  build_table_and_panel();
  build_objects();
  build_receptacles();
  build_buttons();
  build_gripper();
}

World::Impl::~Impl() {
  dJointGroupDestroy(contacts);
  dSpaceDestroy(space);  // destroys the sub-spaces and geoms (cleanup mode is on by default)
  dWorldDestroy(world);
}

void World::Impl::apply_controls() {
  // Cartesian impedance: a spring-damper toward the target pose, as forces on the hand.
  const Eigen::Vector3d p = vec3(dBodyGetPosition(hand)), v = vec3(dBodyGetLinearVel(hand));
  const Eigen::Vector3d f = kKp * (target_pos - p) - kKd * v;
  Eigen::Quaterniond e = target_quat * quat_of(dBodyGetQuaternion(hand)).conjugate();
  if (e.w() < 0) e.coeffs() = -e.coeffs();
  const Eigen::AngleAxisd aa(e);
  const Eigen::Vector3d t = kKr * aa.angle() * aa.axis() - kDr * vec3(dBodyGetAngularVel(hand));
  dBodyAddForce(hand, f.x(), f.y(), f.z());
  dBodyAddTorque(hand, t.x(), t.y(), t.z());
  // Fingers: velocity motors, coupled so the pair closes symmetrically instead of drifting.
  const double q0 = dJointGetSliderPosition(slider[0]), q1 = dJointGetSliderPosition(slider[1]);
  const double mean = 0.5 * (q0 + q1);
  dJointSetSliderParam(slider[0], dParamVel, -kFingerSpeed * grip + kFingerCoupling * (mean - q0));
  dJointSetSliderParam(slider[1], dParamVel, -kFingerSpeed * grip + kFingerCoupling * (mean - q1));
  // The saturated motors squeeze but do not hold the pair centred on the hand: a linkage-like
  // spring on the pair's common shift does (reactions go to the hand through the sliders).
  const double shift = 0.5 * (q0 - q1);
  const double shift_rate =
      0.5 * (dJointGetSliderPositionRate(slider[0]) - dJointGetSliderPositionRate(slider[1]));
  const double centre = -kCentreK * shift - kCentreD * shift_rate;
  dJointAddSliderForce(slider[0], centre);
  dJointAddSliderForce(slider[1], -centre);
  // Buttons: a force-limited return spring; pushing past the threshold latches the lamp.
  for (std::size_t i = 0; i < buttons.size(); ++i) {
    const double q = dJointGetSliderPosition(button_joints[i]);
    dJointSetSliderParam(button_joints[i], dParamVel, -kButtonReturn * q);
    if (q < kLatchTravel) lit[i] = 1;
  }
}

void World::Impl::collide() {
  for (auto& t : touch) t = {0, 0};
  dSpaceCollide(moving_space, this, &near_callback);
  dSpaceCollide2(reinterpret_cast<dGeomID>(moving_space), reinterpret_cast<dGeomID>(fixed_space),
                 this, &near_callback);
}

void World::Impl::check_finite() const {
  for (dBodyID b : {hand, finger[0], finger[1]}) check_body(b);
  for (dBodyID b : objects) check_body(b);
  for (dBodyID b : buttons) check_body(b);
}

void World::Impl::check_body(dBodyID b) const {
  const dReal* p = dBodyGetPosition(b);
  const dReal* v = dBodyGetLinearVel(b);
  const dReal* w = dBodyGetAngularVel(b);
  for (int k = 0; k < 3; ++k)
    if (!std::isfinite(p[k]) || !std::isfinite(v[k]) || !std::isfinite(w[k]))
      throw PhysicsError("non-finite state of body '" +
                         body_names[reinterpret_cast<std::size_t>(dBodyGetData(b))] +
                         "' after physics step " + std::to_string(steps));
}

World::World(const SceneSpec& spec, std::uint64_t seed)
    : impl_(std::make_unique<Impl>(spec, seed)) {}
World::~World() = default;
World::World(World&&) noexcept = default;
World& World::operator=(World&&) noexcept = default;

const SceneSpec& World::spec() const { return impl_->spec; }
const Layout& World::layout() const { return impl_->layout; }
std::uint64_t World::seed() const { return impl_->seed; }
long World::physics_steps() const { return impl_->steps; }

void World::apply_force(int i, const std::array<double, 3>& f) {
  if (i < 0 || static_cast<std::size_t>(i) >= impl_->objects.size())
    throw std::out_of_range("apply_force: object index " + std::to_string(i) + " not in [0, " +
                            std::to_string(impl_->objects.size()) + ")");
  for (int k = 0; k < 3; ++k)
    if (!std::isfinite(f[k]))
      throw std::invalid_argument("apply_force: force[" + std::to_string(k) + "] is not finite");
  dBodyEnable(impl_->objects[i]);
  dBodyAddForce(impl_->objects[i], f[0], f[1], f[2]);
}

void World::physics_step() {
  Impl& w = *impl_;
  w.apply_controls();
  w.collide();
  dWorldStep(w.world, kPhysicsDt);
  dJointGroupEmpty(w.contacts);
  ++w.steps;
  w.check_finite();
}

void World::step(const Action& a) {
  check_action(a);
  Impl& w = *impl_;
  // OSC_POSE deltas are relative to the pose at the time of the action.
  const Eigen::Vector3d p = vec3(dBodyGetPosition(w.hand));
  w.target_pos = p + kActionMetres * Eigen::Vector3d(a[0], a[1], a[2]);
  const Eigen::Vector3d r = kActionRadians * Eigen::Vector3d(a[3], a[4], a[5]);
  const Eigen::Quaterniond q = quat_of(dBodyGetQuaternion(w.hand));
  const double angle = r.norm();
  w.target_quat = angle > 0 ? (Eigen::AngleAxisd(angle, r / angle) * q).normalized() : q;
  w.grip = a[6];
  for (int i = 0; i < kSubsteps; ++i) physics_step();
}

}  // namespace tess::sim
