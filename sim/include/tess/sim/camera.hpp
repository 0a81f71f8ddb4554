// The two cameras' views, and where a point of the world falls in a camera's image: the
// renderer's projection (gluLookAt and glFrustum), for labelling frames with where each entity is.
#pragma once
#include <array>
#include <optional>

#include "tess/sim/world.hpp"

namespace tess::sim {

// The view of camera `id` with the hand at `eef` (agentview ignores it).
CameraView camera_view(CameraId id, const Pose& eef);

// Point p's position in a width x height frame of `view`, in pixels: x from the left edge, y from
// the top, pixel (r, c) covering [c, c + 1) x [r, r + 1). Empty when p is behind the camera or
// outside the frame.
std::optional<std::array<double, 2>> project(const CameraView& view, const std::array<double, 3>& p,
                                             int width, int height);

// The direction from view.eye through image position (x, y) of a width x height frame, in
// project's convention: the points that project to (x, y) are eye + s * ray for s > 0.
std::array<double, 3> pixel_ray(const CameraView& view, double x, double y, int width, int height);

}  // namespace tess::sim
