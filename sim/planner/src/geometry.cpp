// Keep-outs from the observation's object vector and the scene's sizes; the superellipsoid
// inflation 2^(1/8) (cylinder: two terms) or 3^(1/8) (box: three terms) makes it contain the box.
#include "tess/planner/geometry.hpp"

#include <cmath>

#include "tess/sim/layout.hpp"

namespace tess::planner {

namespace {

// The lamps on the riser behind the buttons are the panel's highest point.
constexpr double kPanelX0 = 0.26, kPanelX1 = 0.37, kPanelHalfY = 0.2, kPanelTop = 0.062;

}  // namespace

double horizontal_radius(const sim::ObjectSpec& o) {
  if (o.shape == sim::ObjectShape::cylinder) return 0.5 * o.size[0];
  return 0.5 * std::hypot(o.size[0], o.size[1]);
}

double yaw_of(const double* q) {
  return std::atan2(2 * (q[3] * q[2] + q[0] * q[1]), 1 - 2 * (q[1] * q[1] + q[2] * q[2]));
}

std::vector<Keepout> keepouts(const sim::SceneSpec& spec, const sim::Observation& obs,
                              const std::vector<int>& skip, const Assembly& as, double clearance) {
  const sim::ObjectLayout L = sim::object_layout(spec);
  const double grow = as.radius + clearance;
  std::vector<Keepout> out;
  for (int i = 0; i < L.objects; ++i) {
    bool skipped = false;
    for (int s : skip) skipped |= s == i;
    if (skipped) continue;
    const sim::ObjectSpec& os = spec.objects[i];
    const double* p = &obs.object[L.object_at(i)];
    // An upright object reaches its half height above its centre, a toppled one at most
    // half its largest size.
    const double up = 1 - 2 * (p[3] * p[3] + p[4] * p[4]);
    const double reach =
        up > 0.9 ? 0.5 * os.size[2] : 0.5 * std::max({os.size[0], os.size[1], os.size[2]});
    const double radius = up > 0.9 ? horizontal_radius(os) : reach;
    out.push_back({true, p[0], p[1], 0, radius + grow, radius + grow, p[2] + reach + clearance});
  }
  for (int i = 0; i < L.receptacles; ++i) {
    const sim::ReceptacleSpec& rs = spec.receptacles[i];
    const double* p = &obs.object[L.receptacle_at(i)];
    Keepout k{true, p[0], p[1], yaw_of(p + 3), 0, 0, rs.height + clearance};
    if (rs.shape == sim::ReceptacleShape::bin) {
      k.round = false;
      k.a = k.b = rs.inner + rs.wall + grow;
    } else {
      const double handle = rs.handle ? 0.03 : 0.0;
      k.a = k.b = rs.inner + (rs.shape == sim::ReceptacleShape::mug ? rs.wall : 0) + handle + grow;
    }
    out.push_back(k);
  }
  if (L.buttons > 0)
    out.push_back({false, 0.5 * (kPanelX0 + kPanelX1), 0, 0, 0.5 * (kPanelX1 - kPanelX0) + grow,
                   kPanelHalfY + grow, kPanelTop + clearance});
  return out;
}

bool outside(const Keepout& k, const Assembly& as, const std::array<double, 3>& p) {
  if (p[2] - as.low >= k.top) return true;
  const double dx = p[0] - k.cx, dy = p[1] - k.cy;
  if (k.round) return std::hypot(dx, dy) >= k.a;
  const double c = std::cos(k.yaw), s = std::sin(k.yaw);
  return std::abs(c * dx + s * dy) >= k.a || std::abs(-s * dx + c * dy) >= k.b;
}

Obstacle enclose(const Keepout& k, const Assembly& as) {
  const double s = std::pow(k.round ? 2.0 : 3.0, 1.0 / 8);
  return {k.round, k.cx, k.cy, k.yaw, s * k.a, s * k.b, s * k.top, as.low};
}

double safe_height(const Obstacle& o, double x, double y, double margin) {
  // The horizontal part of f is f itself at the assembly's lowest point on the table.
  const double h = std::exp(clearance(o, {x, y, o.low}));
  const double need = std::exp(margin) - h;
  if (need <= 0) return -1;
  return o.low + o.top * std::pow(need, 1.0 / 8);
}

}  // namespace tess::planner
