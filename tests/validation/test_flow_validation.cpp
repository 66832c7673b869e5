// Steady flux, helix reduction and jamming at the paper's scale (L = 1 m), through the DEM core.
#include <gtest/gtest.h>

#include <cstdio>

#include "dem/measurements.h"
#include "dem/simulation.h"

namespace pipeflow::dem {
namespace {

struct FlowResult {
  double mass_flux = 0;            // kg/s
  double mean_axial_velocity = 0;  // m/s
  bool jammed = false;
  double jam_time = 0;
};

// The paper's material and protocol at diameter ratio df and fill fraction vf.
SceneSpec paper_scene(double df, double vf, double duration) {
  SceneSpec s;
  s.pipe_diameter = df * 1.2e-3;
  s.pipe_length = 1.0;
  s.count = static_cast<std::size_t>(std::lround(1250 * vf * df * df));
  s.timestep = 6e-7;
  s.duration = duration;
  return s;
}

// A helix for the first 0.3 s, then the smooth pipe: the steady state without seconds of free fall.
SceneSpec with_startup_helix(SceneSpec s) {
  s.startup_duration = 0.3;
  s.startup_texture.kind = TextureKind::helix;
  s.startup_texture.wavelength = 0.025;
  return s;
}

FlowResult run_flow(const SceneSpec& scene, double settle_time) {
  Simulation sim(scene);
  FlowStatistics stats(settle_time, scene.jam, true);
  EnergyGuard guard;
  FlowSampler sampler(static_cast<std::int64_t>(std::lround(1e-3 / sim.derived().timestep)), 10, {&stats, &guard});
  run(sim, {&sampler});
  std::printf("N = %zu, Q = %.4g kg/s, <v_z> = %.4g m/s, jammed = %d at %.3g s\n", sim.size(),
              stats.mean_mass_flux(), stats.mean_axial_velocity(), stats.jammed(), stats.jam_time().value_or(-1));
  return {stats.mean_mass_flux(), stats.mean_axial_velocity(), stats.jammed(), stats.jam_time().value_or(0)};
}

TEST(PaperFlow, SmoothFluxAndHelixLawAtDf35) {
  // docs/physics.md §11.1: Q0(3.5) in [6.5, 7.4]e-3 kg/s (the Beverloo fit and the helix series' Q0).
  const FlowResult smooth = run_flow(with_startup_helix(paper_scene(3.5, 0.15, 1.5)), 0.7);
  EXPECT_GE(smooth.mass_flux, 6.5e-3);
  EXPECT_LE(smooth.mass_flux, 7.4e-3);
  EXPECT_FALSE(smooth.jammed);
  // Eqn 9 at lambda = 25 mm: Q/Q0 = 1 - 0.75 x = 0.456 (+-0.05, docs/physics.md §11.2), against the Q0 of the
  // same N and seed (§11.3: compare ratios).
  SceneSpec helix = paper_scene(3.5, 0.15, 1.0);
  helix.texture.kind = TextureKind::helix;
  helix.texture.wavelength = 0.025;
  const FlowResult textured = run_flow(helix, 0.4);
  EXPECT_NEAR(textured.mass_flux / smooth.mass_flux, 0.456, 0.05);
}

TEST(PaperFlow, SmoothPipeAtDf25Jams) {
  // Jamming for Df <= 3 (onset ~0.4 s, half of the runs by ~2 s at Vf = 0.175).
  const FlowResult r = run_flow(paper_scene(2.5, 0.175, 6.0), 0.0);
  EXPECT_TRUE(r.jammed);
}

TEST(PaperFlow, HelixPreventsJammingAtDf25) {
  SceneSpec s = paper_scene(2.5, 0.175, 3.0);
  s.texture.kind = TextureKind::helix;
  s.texture.wavelength = 0.025;
  const FlowResult r = run_flow(s, 0.5);
  EXPECT_FALSE(r.jammed);
  EXPECT_GT(r.mean_axial_velocity, 0.1);
}

}  // namespace
}  // namespace pipeflow::dem
