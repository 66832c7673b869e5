#pragma once
// Small scenes shared by the DEM tests: the paper's material (Table 1, docs/physics.md §1) with explicit bodies.
#include <Eigen/Core>
#include <vector>

#include "dem/scene_spec.h"
#include "dem/simulation.h"

namespace pipeflow::dem::testing {

constexpr double kRadius = 0.6e-3;

// A wide, short pipe without gravity, for collisions far from the wall.
inline SceneSpec open_space(std::vector<BodyState> bodies, double timestep = 6e-7) {
  SceneSpec s;
  s.gravity = 0;
  s.pipe_diameter = 0.02;
  s.pipe_length = 0.02;
  s.duration = 1;
  s.timestep = timestep;
  s.bodies = std::move(bodies);
  return s;
}

inline BodyState body(Eigen::Vector3d position, Eigen::Vector3d velocity = Eigen::Vector3d::Zero(),
                      Eigen::Vector3d spin = Eigen::Vector3d::Zero()) {
  BodyState b;
  b.position = position;
  b.velocity = velocity;
  b.angular_velocity = spin;
  return b;
}

struct CollisionResult {
  double restitution = 0;
  double contact_time = 0;     // s, from touching until the clipped force is zero
  double max_compression = 0;  // m
  double max_energy_error = 0; // largest |E(t) - E(0)| / E(0) during the contact (kinetic + elastic)
};

// Runs until the contact force has vanished after the contact; `normal` is the unit normal of the
// contact pointing towards body 0 and `speed` its impact speed.
inline CollisionResult collide(Simulation& sim, const Eigen::Vector3d& normal, double speed) {
  CollisionResult r;
  const double energy0 = sim.kinetic_energy_translational();
  bool touched = false;
  for (int step = 0; step < 10'000'000; ++step) {
    sim.advance(1);
    const bool force = sim.forces()[0].squaredNorm() > 0;
    if (force) touched = true;
    const double energy = sim.kinetic_energy_translational() + sim.elastic_energy();
    r.max_energy_error = std::max(r.max_energy_error, std::abs(energy - energy0) / energy0);
    r.max_compression = std::max(r.max_compression, sim.max_overlap() * kRadius);
    if (touched && !force) {
      r.contact_time = sim.time();
      break;
    }
  }
  const Eigen::Vector3d relative =
      sim.size() > 1 ? Eigen::Vector3d(sim.velocities()[0] - sim.velocities()[1]) : sim.velocities()[0];
  r.restitution = relative.dot(normal) / speed;
  return r;
}

// Two spheres touching at t = 0, approaching head-on along x at relative speed `speed`.
inline CollisionResult head_on_pair(SceneSpec base, double speed) {
  base.bodies = {body({-kRadius, 0, 0.01}, {0.5 * speed, 0, 0}), body({kRadius, 0, 0.01}, {-0.5 * speed, 0, 0})};
  Simulation sim(base);
  return collide(sim, -Eigen::Vector3d::UnitX(), speed);
}

// One sphere touching the wall at t = 0, moving into it at `speed`.
inline CollisionResult wall_impact(SceneSpec base, double speed) {
  const double x = 0.5 * base.pipe_diameter - kRadius;
  base.bodies = {body({x, 0, 0.01}, {speed, 0, 0})};
  Simulation sim(base);
  return collide(sim, -Eigen::Vector3d::UnitX(), speed);
}

}  // namespace pipeflow::dem::testing
