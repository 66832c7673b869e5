#pragma once
// The benchmark scene of docs/physics.md and issue 2 that the core's benchmarks share: d = 1.2 mm,
// Vf = 0.15, the paper's material, dt = 6e-7 s, smooth wall, at rest but for the paper's radial
// velocities; Df = 3.5 and L = 1 m (N = 2297) unless a benchmark sizes it otherwise.
#include <cmath>

#include "dem/scene_spec.h"

namespace pipeflow::bench {

inline constexpr double kDiameter = 1.2e-3;  // m
inline constexpr double kFill = 0.15;

// N = Vf pipe volume / sphere volume = 1.5 Vf Df^2 L / d.
inline double spheres_for(double pipe_diameters, double length) {
  return 1.5 * kFill * pipe_diameters * pipe_diameters * length / kDiameter;
}

inline dem::SceneSpec benchmark_scene(double pipe_diameters = 3.5, double length = 1.0) {
  dem::SceneSpec s;
  s.seed = 1;
  s.particle_diameter = kDiameter;
  s.pipe_diameter = pipe_diameters * kDiameter;
  s.pipe_length = length;
  s.count = static_cast<std::size_t>(std::lround(spheres_for(pipe_diameters, length)));
  s.material.density = 2650;
  s.material.young_modulus = 1e8;
  s.material.poisson_ratio = 0.24;
  s.material.friction = 0.5;
  s.material.restitution = 0.5;
  s.timestep = 6e-7;
  s.gravity = 9.81;
  s.duration = 10.0;  // only bounds the run; the benchmarks advance step by step
  return s;
}

// The helix of the paper's study, wavelength 25 mm (1760 beads in 1 m).
inline void add_helix(dem::SceneSpec& s) {
  s.texture.kind = dem::TextureKind::helix;
  s.texture.wavelength = 0.025;
  s.texture.beads_per_wavelength = 44;
  s.texture.bead_diameter_ratio = 0.1;
}

}  // namespace pipeflow::bench
