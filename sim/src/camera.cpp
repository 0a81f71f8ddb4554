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

std::optional<std::array<double, 2>> project(const CameraView& view, const std::array<double, 3>& p,
                                             int width, int height) {
  const Eigen::Vector3d eye(view.eye[0], view.eye[1], view.eye[2]);
  const Eigen::Vector3d f =
      (Eigen::Vector3d(view.target[0], view.target[1], view.target[2]) - eye).normalized();
  const Eigen::Vector3d s =
      f.cross(Eigen::Vector3d(view.up[0], view.up[1], view.up[2])).normalized();
  const Eigen::Vector3d u = s.cross(f);
  const Eigen::Vector3d d = Eigen::Vector3d(p[0], p[1], p[2]) - eye;
  const double depth = d.dot(f);
  if (!(depth > 0)) return std::nullopt;
  // Normalised device coordinates of a symmetric frustum with vertical field of view fovy.
  const double t = std::tan(view.fovy_deg * M_PI / 360);
  const double ndc_y = d.dot(u) / (depth * t), ndc_x = d.dot(s) / (depth * t * width / height);
  const double x = (ndc_x + 1) / 2 * width, y = (1 - ndc_y) / 2 * height;
  if (!(x >= 0 && x < width && y >= 0 && y < height)) return std::nullopt;
  return std::array<double, 2>{x, y};
}

}  // namespace tess::sim
