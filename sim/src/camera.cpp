// Camera views and the pinhole projection the renderer draws with.
#include "tess/sim/camera.hpp"

#include <Eigen/Geometry>
#include <cmath>

namespace tess::sim {

CameraView camera_view(CameraId id, const Pose& eef) {
  CameraView v;
  if (id == CameraId::agentview) {
    v.eye = {0.62, 0, 0.62};
    v.target = {-0.04, 0, 0};
    v.fovy_deg = 50;
    return v;
  }
  // Eye in hand: just ahead of the palm, looking down past the fingers.
  const Eigen::Quaterniond q(eef.quat[3], eef.quat[0], eef.quat[1], eef.quat[2]);
  const Eigen::Vector3d p(eef.pos[0], eef.pos[1], eef.pos[2]);
  const Eigen::Vector3d eye = p + q * Eigen::Vector3d(0.05, 0, 0.05);
  const Eigen::Vector3d target = p + q * Eigen::Vector3d(0.02, 0, -0.1);
  const Eigen::Vector3d up = q * Eigen::Vector3d(1, 0, 0);
  v.eye = {eye.x(), eye.y(), eye.z()};
  v.target = {target.x(), target.y(), target.z()};
  v.up = {up.x(), up.y(), up.z()};
  v.fovy_deg = 75;
  return v;
}

namespace {

// gluLookAt's frame: forward f, side s, up u; and tan of half the vertical field of view.
struct Frame {
  Eigen::Vector3d eye, f, s, u;
  double t;
};

Frame frame_of(const CameraView& view) {
  Frame b;
  b.eye = Eigen::Vector3d(view.eye[0], view.eye[1], view.eye[2]);
  b.f = (Eigen::Vector3d(view.target[0], view.target[1], view.target[2]) - b.eye).normalized();
  b.s = b.f.cross(Eigen::Vector3d(view.up[0], view.up[1], view.up[2])).normalized();
  b.u = b.s.cross(b.f);
  b.t = std::tan(view.fovy_deg * M_PI / 360);
  return b;
}

}  // namespace

std::optional<std::array<double, 2>> project(const CameraView& view, const std::array<double, 3>& p,
                                             int width, int height) {
  const Frame b = frame_of(view);
  const Eigen::Vector3d d = Eigen::Vector3d(p[0], p[1], p[2]) - b.eye;
  const double depth = d.dot(b.f);
  if (!(depth > 0)) return std::nullopt;
  // Normalised device coordinates of a symmetric frustum with vertical field of view fovy.
  const double ndc_y = d.dot(b.u) / (depth * b.t),
               ndc_x = d.dot(b.s) / (depth * b.t * width / height);
  const double x = (ndc_x + 1) / 2 * width, y = (1 - ndc_y) / 2 * height;
  if (!(x >= 0 && x < width && y >= 0 && y < height)) return std::nullopt;
  return std::array<double, 2>{x, y};
}

std::array<double, 3> pixel_ray(const CameraView& view, double x, double y, int width, int height) {
  const Frame b = frame_of(view);
  const double ndc_x = 2 * x / width - 1, ndc_y = 1 - 2 * y / height;
  const Eigen::Vector3d r = b.f + ndc_x * b.t * width / height * b.s + ndc_y * b.t * b.u;
  return {r.x(), r.y(), r.z()};
}

}  // namespace tess::sim
