// Projection: a view's target lands in the frame's centre, points behind the camera or outside
// the frame have no pixel, and each entity's projected centre is drawn in that entity's colour
// in both cameras' rendered frames.
#include "tess/sim/camera.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "helpers.hpp"
#include "tess/sim/renderer.hpp"

namespace tess::sim {
namespace {

// Cosine between a rendered pixel and a colour: shading scales all three channels alike.
double hue_match(const Image& img, const std::array<double, 2>& at, const Rgb& c) {
  const std::uint8_t* p =
      &img.data[(static_cast<std::size_t>(at[1]) * img.width + static_cast<std::size_t>(at[0])) *
                3];
  const double dot = p[0] * c.r + p[1] * c.g + p[2] * c.b;
  return dot / (std::hypot(p[0], p[1], p[2]) * std::hypot(c.r, c.g, c.b) + 1e-12);
}

TEST(Camera, TargetAtTheCentreAndPointsOutsideHaveNoPixel) {
  CameraView v;
  v.eye = {1, 0, 1};
  v.target = {0, 0, 0};
  v.fovy_deg = 60;
  const auto centre = project(v, v.target, 84, 64);
  ASSERT_TRUE(centre);
  EXPECT_NEAR((*centre)[0], 42, 1e-9);
  EXPECT_NEAR((*centre)[1], 32, 1e-9);
  // Up in the world is up in the frame (smaller y); behind the eye or far aside is nowhere.
  EXPECT_LT((*project(v, {0, 0, 0.1}, 84, 64))[1], 32);
  EXPECT_FALSE(project(v, {2, 0, 2}, 84, 64));
  EXPECT_FALSE(project(v, {0, 5, 0}, 84, 64));
}

// pixel_ray inverts project: the ray through a point's pixel passes through the point.
TEST(Camera, PixelRayPassesThroughWhatProjectsThere) {
  int checked = 0;
  for (const Pose& eef :
       {Pose{{0.1, -0.05, 1.0}, {0, 0, 0, 1}}, Pose{{0, 0.1, 0.9}, {0.1, 0, 0, 0.995}}})
    for (CameraId id : {CameraId::agentview, CameraId::eye_in_hand}) {
      const CameraView v = camera_view(id, eef);
      for (const std::array<double, 3>& p :
           {std::array<double, 3>{0.05, 0.02, 0.82}, {-0.1, 0.1, 0.8}, {0.12, -0.08, 0.85}}) {
        const auto at = project(v, p, 84, 64);
        if (!at) continue;
        const std::array<double, 3> r = pixel_ray(v, (*at)[0], (*at)[1], 84, 64);
        const double d[3] = {p[0] - v.eye[0], p[1] - v.eye[1], p[2] - v.eye[2]};
        const double cross[3] = {r[1] * d[2] - r[2] * d[1], r[2] * d[0] - r[0] * d[2],
                                 r[0] * d[1] - r[1] * d[0]};
        EXPECT_NEAR(std::hypot(cross[0], cross[1], cross[2]) /
                        (std::hypot(r[0], r[1], r[2]) * std::hypot(d[0], d[1], d[2])),
                    0, 1e-12);
        EXPECT_GT(r[0] * d[0] + r[1] * d[1] + r[2] * d[2], 0);  // in front, not behind
        ++checked;
      }
    }
  EXPECT_GE(checked, 4);
}

TEST(Camera, EntitiesAreDrawnWhereTheyProject) {
  const SceneSpec spec = default_scene();
  Renderer r(84, 84);
  int checked = 0;
  for (std::uint64_t seed : {1, 2, 3}) {
    World w(spec, seed);
    for (CameraId id : {CameraId::agentview, CameraId::eye_in_hand}) {
      EXPECT_EQ(w.camera(id).eye, camera_view(id, w.eef()).eye);
      const Image img = r.render(w, id, 84, 84);
      for (int i = 0; i < static_cast<int>(spec.objects.size()); ++i)
        if (const auto at = project(w.camera(id), w.object(i).pos, 84, 84)) {
          EXPECT_GT(hue_match(img, *at, spec.objects[static_cast<std::size_t>(i)].color), 0.97)
              << "object " << i << " seed " << seed;
          ++checked;
        }
      for (int i = 0; i < static_cast<int>(spec.buttons.size()); ++i)
        if (const auto at = project(w.camera(id), w.button(i).pos, 84, 84)) {
          EXPECT_GT(hue_match(img, *at, spec.buttons[static_cast<std::size_t>(i)].color), 0.9)
              << "button " << i << " seed " << seed;
          ++checked;
        }
    }
  }
  EXPECT_GE(checked, 3 * 8);  // every object and button in agentview at least
}

}  // namespace
}  // namespace tess::sim
