#pragma once
// Overlap geometry: whether two spheres, a sphere and the wall, or a sphere and the beads touch, and
// the compression xi and contact normal where they do. Internal to the core.
#include <Eigen/Core>
#include <cmath>

#include "dem/neighbor_list.h"
#include "dem/simulation_state.h"

namespace pipeflow::dem {

// Overlap of a sphere at a with one at b whose radii sum to `contact`: xi > 0 and the unit normal
// from b to a when they touch (for pairs of bodies and for bodies against beads).
inline bool sphere_overlap(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double contact, double length,
                           double& xi, Eigen::Vector3d& n) {
  Eigen::Vector3d d = a - b;
  d.z() = wrap_axial(d.z(), length);
  const double r2 = d.squaredNorm();
  if (r2 >= contact * contact) return false;
  const double r = std::sqrt(r2);
  xi = contact - r;
  n = d * (1.0 / r);  // one division, not three
  return true;
}

// Overlap of a body at p with the cylinder wall; n points from the wall towards the axis.
inline bool wall_overlap(const Eigen::Vector3d& p, const Geometry& g, double& xi, Eigen::Vector3d& n) {
  const double r2 = p.x() * p.x() + p.y() * p.y();
  const double inner = g.wall_radius - g.radius;
  if (r2 <= inner * inner) return false;
  const double r = std::sqrt(r2);
  xi = r - inner;
  const double inverse = -1.0 / r;
  n = Eigen::Vector3d(p.x() * inverse, p.y() * inverse, 0);
  return true;
}

// Whether a body at p can touch a bead at all (anywhere, when the beads narrow the pipe below a
// particle diameter).
inline bool near_beads(const Eigen::Vector3d& p, const Geometry& g) {
  const double reach = g.wall_radius - g.radius - g.bead_radius;
  return reach <= 0 || p.x() * p.x() + p.y() * p.y() > reach * reach;
}

}  // namespace pipeflow::dem
