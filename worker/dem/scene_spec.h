#pragma once
// A data-only description of one run, in SI units, as the core consumes it. The service-side scene
// (proto) is validated and translated into this at the boundary; the core checks only what it must to
// run safely.
#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

#include "dem/contact_params.h"
#include "dem/texture.h"

namespace pipeflow::dem {

struct BodyState {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();          // m
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();          // m/s
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();  // rad/s
};

struct JamCriterion {
  double speed = 1e-3;     // m/s
  double duration = 0.5;   // s
  bool stop_run = true;
};

struct SceneSpec {
  std::uint64_t seed = 1;
  double particle_diameter = 1.2e-3;  // m
  Material material;
  // Random filling: count spheres at random non-overlapping positions with radial velocity uniform in
  // [-radial_speed, radial_speed]. Ignored when bodies is not empty.
  std::size_t count = 0;
  double radial_speed = 0.01;  // m/s
  std::vector<BodyState> bodies;

  double pipe_diameter = 4.8e-3;  // m, nominal D
  double pipe_length = 1.0;       // m, periodic in z
  TextureSpec texture;

  double duration = 0;                  // s
  std::optional<double> timestep;       // s; timestep_fraction x T_col(1 m/s) when unset
  double timestep_fraction = 1.0 / 84;  // of T_col(1 m/s) of the stiffest contact type, in (0, 1/30]
  double gravity = 9.81;                // m/s^2, magnitude
  // Unit direction of gravity: the pipe axis downwards. Tests turn it across the pipe to press a
  // sphere onto the wall.
  Eigen::Vector3d gravity_direction = -Eigen::Vector3d::UnitZ();
  double startup_duration = 0;          // s
  TextureSpec startup_texture;          // texture during the startup
  double neighbor_skin = 0.3;           // fraction of the particle diameter
  double max_overlap = 0.75;            // fraction of the particle radius

  double sample_interval = 1e-3;        // s
  int slabs = 0;                        // 0: round(length / particle diameter)
  double snapshot_interval = 0;         // s; 0: the final state only
  std::optional<double> settle_time;    // s; default: the startup duration
  JamCriterion jam;
};

}  // namespace pipeflow::dem
