// Keep-out volumes of a scene as the planner sees it in an observation (objects, receptacles,
// the button panel), the exact test of a point against one, and the superellipsoid that
// encloses it for the NLP.
#pragma once
#include <array>
#include <vector>

#include "tess/planner/path_nlp.hpp"
#include "tess/sim/observation.hpp"

namespace tess::planner {

inline constexpr double kPadHalf = 0.0225;  // the finger pads reach this far below the eef (m)

// An upright cylinder or turned box standing on the table, already grown horizontally by the
// carried assembly's radius and the clearance, and upward by the clearance.
struct Keepout {
  bool round = true;
  double cx = 0, cy = 0, yaw = 0;
  double a = 0, b = 0;  // radius, or half-widths along the box's own x and y (m)
  double top = 0;       // m
};

// What keeps out of the way while moving: the assembly hanging below the eef.
struct Assembly {
  double radius = 0.03;   // m, horizontal
  double low = kPadHalf;  // m from the eef down to its lowest point
};

// Every keep-out of the scene in `obs` except the objects listed in `skip`.
std::vector<Keepout> keepouts(const sim::SceneSpec& spec, const sim::Observation& obs,
                              const std::vector<int>& skip, const Assembly& assembly,
                              double clearance);

// Whether the assembly with its eef at p is clear of k: outside its footprint or above its top.
bool outside(const Keepout& k, const Assembly& assembly, const std::array<double, 3>& p);

// The superellipsoid (exponent 8) that contains k's box, for the NLP.
Obstacle enclose(const Keepout& k, const Assembly& assembly);

// The lowest eef height at (x, y) with clearance level log f >= margin, or -1 when the
// obstacle does not reach over (x, y).
double safe_height(const Obstacle& o, double x, double y, double margin = 0.05);

// How far an upright object reaches from its centre across the table: boxes and the cross to
// their corners, a cylinder to its radius.
double horizontal_radius(const sim::ObjectSpec& o);

// Yaw about z of an x, y, z, w quaternion.
double yaw_of(const double* q);

}  // namespace tess::planner
