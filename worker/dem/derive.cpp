// The constants the core derives from a scene, and the limits it checks on the way.
#include "dem/simulation.h"

#include <cmath>
#include <numbers>

#include "dem/errors.h"
#include "dem/limits.h"
#include "dem/restitution.h"
#include "dem/simulation_state.h"

namespace pipeflow::dem {

Effects Effects::for_scene(const SceneSpec& scene, const WallGeometry& wall) {
  Effects e;
  e.normal_damping = scene.material.restitution < 1.0;
  e.damping_model = scene.material.normal_damping;
  e.normal_force_clip = scene.material.normal_force_clip || !e.normal_damping;
  e.tangential = scene.material.friction > 0.0;
  e.friction_cap = scene.material.friction_cap;
  e.beads = !wall.beads.empty();
  e.gravity = scene.gravity != 0.0;
  return e;
}

namespace {

void require(bool ok, const std::string& message) {
  if (!ok) throw ConfigError(message);
}

}  // namespace

ContactParams bead_params(const SceneSpec& scene, const Derived& d, const WallGeometry& wall) {
  if (wall.beads.empty()) return {};
  ContactParams p = make_contact_params(scene.material, d.particle_radius, d.particle_mass,
                                        0.5 * wall.bead_diameter, 0);
  if (scene.material.bead_damping == BeadDamping::particle_values) {
    if (scene.material.normal_damping == NormalDamping::viscoelastic) {
      set_viscoelastic_dissipation(p, d.particle_particle.a_n, scene.material);
    } else {
      p.damp_n = d.particle_particle.damp_n;
      p.damp_t = d.particle_particle.damp_t;
    }
  }
  return p;
}

Derived derive(const SceneSpec& s) {
  const Material& m = s.material;
  require(s.particle_diameter > 0, "particle diameter must be > 0");
  require(m.density > 0, "density must be > 0");
  require(m.young_modulus > 0, "Young's modulus must be > 0");
  require(m.poisson_ratio > limits::kMinPoissonRatio && m.poisson_ratio < limits::kMaxPoissonRatio,
          format_message("Poisson ratio must lie in (%g, %g)", limits::kMinPoissonRatio, limits::kMaxPoissonRatio));
  require(m.friction >= 0, "friction must be >= 0");
  require(m.restitution > 0 && m.restitution <= limits::kMaxRestitution,
          format_message("restitution must lie in (0, %g]", limits::kMaxRestitution));
  require(m.restitution_speed > 0, "restitution speed must be > 0");
  require(s.pipe_diameter > limits::kMinPipeDiameter * s.particle_diameter,
          "the pipe diameter must exceed the particle diameter");
  require(s.pipe_length >= limits::kMinPipeLength * s.particle_diameter,
          format_message("the pipe length must be at least %g particle diameters", limits::kMinPipeLength));
  require(s.duration > 0, "the duration must be > 0");
  require(s.startup_duration >= 0 && s.startup_duration <= s.duration,
          "the startup must lie within the duration");
  require(s.neighbor_skin > 0 && s.neighbor_skin <= limits::kMaxNeighborSkin,
          format_message("the neighbour skin must lie in (0, %g] diameters", limits::kMaxNeighborSkin));
  require(s.max_overlap > 0 && s.max_overlap <= limits::kMaxOverlapLimit,
          format_message("the overlap limit must lie in (0, %g] radii", limits::kMaxOverlapLimit));
  require(std::isfinite(s.gravity), "gravity must be finite");
  require(s.sample_interval > 0, "the sample interval must be > 0");
  require(s.snapshot_interval >= 0, "the snapshot interval must be >= 0");
  require(s.bodies.empty() ? s.count > 0 : true, "a scene needs at least one particle");
  require((s.bodies.empty() ? s.count : s.bodies.size()) <= limits::kMaxBodies,
          format_message("a scene has at most %g particles", limits::kMaxBodies));
  const bool damped = m.restitution < 1;
  const bool viscoelastic = damped && m.normal_damping == NormalDamping::viscoelastic;
  if (viscoelastic && m.normal_force_clip)
    require(pade_in_range(m.restitution), "restitution below the range of the Padé approximant");
  else if (damped)
    require(calibration_in_range(m.restitution),
            format_message("restitution below %g, the range of the damping calibration",
                           limits::kMinCalibratedRestitution));

  Derived d;
  d.particles = s.bodies.empty() ? s.count : s.bodies.size();
  d.particle_radius = 0.5 * s.particle_diameter;
  d.particle_mass = 4.0 / 3.0 * std::numbers::pi * std::pow(d.particle_radius, 3) * m.density;
  d.particle_inertia = 0.4 * d.particle_mass * d.particle_radius * d.particle_radius;
  if (viscoelastic) d.restitution_beta = restitution_beta(m.restitution, m.restitution_speed, m.normal_force_clip);
  const double r = d.particle_radius, mass = d.particle_mass;
  d.particle_particle = make_contact_params(m, r, mass, r, mass);
  d.particle_wall = make_contact_params(m, r, mass, 0, 0);

  for (const auto* texture : {&s.texture, &s.startup_texture}) {
    if (texture->kind == TextureKind::none) continue;
    require(texture->wavelength > 0, "the texture wavelength must be > 0");
    require(texture->beads_per_wavelength >= limits::kMinBeadsPerWavelength,
            format_message("a texture needs at least %d bead per wavelength", limits::kMinBeadsPerWavelength));
    require(texture->bead_diameter_ratio > 0, "the bead diameter ratio must be > 0");
    require(std::isfinite(texture->start_angle), "the texture start angle must be finite");
  }
  d.wall = make_wall(s.texture, s.pipe_diameter, s.pipe_length, s.seed);
  d.startup_wall = s.startup_duration > 0
                       ? make_wall(s.startup_texture, s.pipe_diameter, s.pipe_length, s.seed)
                       : d.wall;
  // Beads that narrow the pipe below a particle diameter are allowed (a sieve); beads that fill it are not.
  for (const WallGeometry* wall : {&d.wall, &d.startup_wall})
    require(wall->bead_diameter < wall->diameter,
            format_message("the beads fill the pipe: bead diameter %.6g m is not smaller than the pipe diameter",
                   wall->bead_diameter));
  d.particle_bead = bead_params(s, d, d.wall.beads.empty() ? d.startup_wall : d.wall);

  // The stiffest contact type sets the timestep: pairs, the wall, and beads where there are any.
  d.collision_time = collision_time(d.particle_wall, 1.0);
  if (d.particles > 1) d.collision_time = std::min(d.collision_time, collision_time(d.particle_particle, 1.0));
  if (d.particle_bead.rho_el > 0) d.collision_time = std::min(d.collision_time, collision_time(d.particle_bead, 1.0));
  // tests/dem/test_stability.cpp checks the restitution at this limit.
  d.max_timestep = d.collision_time / limits::kMinStepsPerCollision;
  if (s.timestep) {
    require(*s.timestep > 0, "the timestep must be > 0");
    require(*s.timestep <= d.max_timestep,
            format_message("the timestep exceeds the stable limit T_col(1 m/s)/%g = %.4g s for this scene",
                           limits::kMinStepsPerCollision, d.max_timestep));
    d.timestep = *s.timestep;
  } else {
    require(s.timestep_fraction > 0 && s.timestep_fraction <= 1.0 / limits::kMinStepsPerCollision,
            format_message("the timestep fraction must lie in (0, 1/%g] of the collision time",
                           limits::kMinStepsPerCollision));
    d.timestep = d.collision_time * s.timestep_fraction;
  }
  // The same words whether the scene gave the timestep or its fraction, so that a resolved scene (which
  // holds the timestep) reports its run as the scene it was resolved from.
  d.timestep_rule = format_message("T_col(1 m/s)/%.4g of the stiffest contact type (eqn 5)", d.collision_time / d.timestep);
  d.total_steps = std::llround(s.duration / d.timestep);
  d.startup_steps = std::llround(s.startup_duration / d.timestep);
  require(s.startup_duration == 0 || d.startup_steps > 0, "the startup must last at least one timestep");
  d.slabs = s.slabs > 0 ? s.slabs : std::max(1, static_cast<int>(std::lround(s.pipe_length / s.particle_diameter)));
  d.settle_time = s.settle_time.value_or(s.startup_duration);
  d.neighbor_cutoff = s.particle_diameter * (1.0 + s.neighbor_skin);
  return d;
}

}  // namespace pipeflow::dem
