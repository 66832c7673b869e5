#pragma once
// Flow-level runs of the paper's scenes through the DEM core, shared by the `flow` tier (tests/flow/)
// and the `long` tier (tests/validation/).
#include <cmath>
#include <cstdint>
#include <cstdio>

#include "dem/measurements.h"
#include "dem/simulation.h"

namespace pipeflow::testing {

struct FlowResult {
  double mass_flux = 0;            // kg/s, Q = N m <v_z> / L after the settle time
  double mean_axial_velocity = 0;  // m/s, downward positive, after the settle time
  bool jammed = false;
  double jam_time = 0;             // s; 0 when not jammed
};

// The paper's material and protocol (docs/physics.md §1) at diameter ratio df and fill fraction vf in a
// pipe of the given length (the paper's is 1 m).
inline dem::SceneSpec paper_scene(double df, double vf, double duration, double length = 1.0,
                                  std::uint64_t seed = 1) {
  dem::SceneSpec s;
  s.seed = seed;
  s.pipe_diameter = df * 1.2e-3;
  s.pipe_length = length;
  s.count = static_cast<std::size_t>(std::lround(1250 * vf * df * df * length));
  s.timestep = 6e-7;
  s.duration = duration;
  return s;
}

// The paper's helix of wavelength lambda (44 beads per turn, d_s = D/10) on the wall.
inline dem::SceneSpec with_helix(dem::SceneSpec s, double wavelength = 0.025) {
  s.texture.kind = dem::TextureKind::helix;
  s.texture.wavelength = wavelength;
  return s;
}

// A 25 mm helix for the first 0.3 s, then the smooth pipe: the steady state without seconds of free fall
// (docs/physics.md §15).
inline dem::SceneSpec with_startup_helix(dem::SceneSpec s) {
  s.startup_duration = 0.3;
  s.startup_texture.kind = dem::TextureKind::helix;
  s.startup_texture.wavelength = 0.025;
  return s;
}

// Runs the scene with samples every 1 ms (statistics from settle_time on) and prints what it measured.
inline FlowResult run_flow(const dem::SceneSpec& scene, double settle_time) {
  dem::Simulation sim(scene);
  dem::FlowStatistics stats(settle_time, scene.jam, true);
  dem::EnergyGuard guard;
  dem::FlowSampler sampler(static_cast<std::int64_t>(std::lround(1e-3 / sim.derived().timestep)), 10,
                           {&stats, &guard});
  dem::run(sim, {&sampler});
  const FlowResult r{stats.mean_mass_flux(), stats.mean_axial_velocity(), stats.jammed(),
                     stats.jam_time().value_or(0)};
  std::printf("seed %llu, N = %zu: Q = %.4g kg/s, <v_z> = %.4g m/s, jammed = %d at %.3g s\n",
              static_cast<unsigned long long>(scene.seed), sim.size(), r.mass_flux, r.mean_axial_velocity,
              r.jammed, r.jam_time);
  return r;
}

}  // namespace pipeflow::testing
