// Reading a World: poses, finger and button state, the object vector, drawables and cameras.
#include <cmath>

#include "tess/sim/camera.hpp"
#include "tess/sim/observation.hpp"
#include "world_impl.hpp"

namespace tess::sim {

namespace {

Pose pose_of(dBodyID b) {
  const dReal* p = dBodyGetPosition(b);
  const dReal* q = dBodyGetQuaternion(b);
  return {{p[0], p[1], p[2]}, {q[1], q[2], q[3], q[0]}};
}

std::array<double, 3> arr3(const dReal* v) { return {v[0], v[1], v[2]}; }

void check_index(int i, std::size_t n, const char* what) {
  if (i < 0 || static_cast<std::size_t>(i) >= n)
    throw std::out_of_range(std::string(what) + " index " + std::to_string(i) + " not in [0, " +
                            std::to_string(n) + ")");
}

Drawable drawable_of(const Visual& v) {
  Drawable d;
  d.color = v.color;
  if (dGeomGetClass(v.geom) == dCylinderClass) {
    dReal r, l;
    dGeomCylinderGetParams(v.geom, &r, &l);
    d.kind = Drawable::Kind::cylinder;
    d.size = {2 * r, 2 * r, l};
  } else {
    dVector3 s;
    dGeomBoxGetLengths(v.geom, s);
    d.size = {s[0], s[1], s[2]};
  }
  d.pos = arr3(dGeomGetPosition(v.geom));
  const dReal* R = dGeomGetRotation(v.geom);  // 3 x 4, row-major with padding
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) d.rot[3 * r + c] = R[4 * r + c];
  return d;
}

}  // namespace

Pose World::eef() const { return pose_of(impl_->hand); }
std::array<double, 3> World::eef_velocity() const { return arr3(dBodyGetLinearVel(impl_->hand)); }

std::array<double, 2> World::gripper_qpos() const {
  return {0.04 + dJointGetSliderPosition(impl_->slider[0]),
          -(0.04 + dJointGetSliderPosition(impl_->slider[1]))};
}

Pose World::object(int i) const {
  check_index(i, impl_->objects.size(), "object");
  return pose_of(impl_->objects[i]);
}

std::array<double, 3> World::object_velocity(int i) const {
  check_index(i, impl_->objects.size(), "object");
  return arr3(dBodyGetLinearVel(impl_->objects[i]));
}

std::array<double, 3> World::object_start(int i) const {
  check_index(i, impl_->objects.size(), "object");
  return impl_->starts[i];
}

Pose World::receptacle(int i) const {
  check_index(i, impl_->receptacle_poses.size(), "receptacle");
  return impl_->receptacle_poses[i];
}

Pose World::button(int i) const {
  check_index(i, impl_->buttons.size(), "button");
  return pose_of(impl_->buttons[i]);
}

double World::button_travel(int i) const {
  check_index(i, impl_->buttons.size(), "button");
  return dJointGetSliderPosition(impl_->button_joints[i]);
}

bool World::lamp_lit(int i) const {
  check_index(i, impl_->buttons.size(), "button");
  return impl_->lit[i] != 0;
}

bool World::finger_touches(int i, int f) const {
  check_index(i, impl_->objects.size(), "object");
  check_index(f, 2, "finger");
  return impl_->touch[i][f] != 0;
}

ObjectLayout object_layout(const SceneSpec& spec) {
  return {static_cast<int>(spec.objects.size()), static_cast<int>(spec.receptacles.size()),
          static_cast<int>(spec.buttons.size())};
}

std::vector<double> World::object_vector() const {
  std::vector<double> v;
  v.reserve(object_layout(impl_->spec).size());
  auto push_pose = [&v](const Pose& p) {
    v.insert(v.end(), p.pos.begin(), p.pos.end());
    v.insert(v.end(), p.quat.begin(), p.quat.end());
  };
  for (std::size_t i = 0; i < impl_->objects.size(); ++i) push_pose(object(static_cast<int>(i)));
  for (const Pose& p : impl_->receptacle_poses) push_pose(p);
  for (std::size_t i = 0; i < impl_->buttons.size(); ++i) {
    const Pose p = button(static_cast<int>(i));
    v.insert(v.end(), p.pos.begin(), p.pos.end());
    v.push_back(button_travel(static_cast<int>(i)));
    v.push_back(impl_->lit[i] ? 1.0 : 0.0);
  }
  return v;
}

std::vector<Drawable> World::drawables() const {
  std::vector<Drawable> out;
  out.reserve(impl_->visuals.size() + impl_->buttons.size());
  for (const Visual& v : impl_->visuals) out.push_back(drawable_of(v));
  // Lamps sit on the panel's riser behind their buttons; unlit ones are a dark shade.
  for (std::size_t i = 0; i < impl_->buttons.size(); ++i) {
    const Rgb c = impl_->spec.buttons[i].color;
    Drawable d;
    d.kind = Drawable::Kind::cylinder;
    d.size = {0.024, 0.024, 0.012};
    d.pos = {kRiserX, impl_->layout.buttons[i].y, kRiserTop + d.size[2] / 2};
    d.emissive = impl_->lit[i] != 0;
    d.color = d.emissive ? c : Rgb{0.15f + 0.2f * c.r, 0.15f + 0.2f * c.g, 0.15f + 0.2f * c.b};
    out.push_back(d);
  }
  return out;
}

CameraView World::camera(CameraId id) const { return camera_view(id, eef()); }

}  // namespace tess::sim
