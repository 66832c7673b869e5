// Flow measurements (eqn 6, Q = N m <v_z> / L, the flux through z = 0), statistics, jam detection and
// the run loop with its startup phase and observers.
#include <gtest/gtest.h>

#include "dem/measurements.h"
#include "scenes.h"

namespace pipeflow::dem {
namespace {

using testing::body;

TEST(MeasureFlow, SlabsFollowEquationSix) {
  // Four bodies in slab 0 falling at 2 m/s, one in slab 2 rising at 1 m/s; 4 slabs of 5 mm.
  std::vector<BodyState> bodies;
  for (int k = 0; k < 4; ++k) bodies.push_back(body({-3e-3 + 2e-3 * k, 0, 2.5e-3}, {0, 0, -2.0}));
  bodies.push_back(body({0, 0, 12.5e-3}, {0, 0, 1.0}));
  Simulation sim(testing::open_space(bodies));
  const FlowSample s = measure_flow(sim, 4, sim.images(), 0);

  const double volume = 4.0 / 3.0 * M_PI * std::pow(testing::kRadius, 3);
  const double section = M_PI * 0.02 * 0.02 / 4;
  const double mass = volume * 2650;
  ASSERT_EQ(s.packing_fraction.size(), 4u);
  EXPECT_NEAR(s.packing_fraction[0], 4 * volume / (section * 5e-3), 1e-15);
  EXPECT_EQ(s.packing_fraction[1], 0.0);
  EXPECT_NEAR(s.axial_velocity[0], 2.0, 1e-15);
  EXPECT_NEAR(s.axial_velocity[2], -1.0, 1e-15);
  EXPECT_NEAR(s.slab_mass_flux[0], 2650 * s.packing_fraction[0] * 2.0 * section, 1e-15);
  // The slab at z = 0 carries its momentum over its height: rho V (4 bodies at 2 m/s) / dz.
  EXPECT_NEAR(s.mass_flux_z0, 2650 * 4 * volume * 2.0 / 5e-3, 1e-15);
  EXPECT_NEAR(s.mean_axial_velocity, (4 * 2.0 - 1.0) / 5, 1e-15);
  EXPECT_NEAR(s.mass_flux, mass * (4 * 2.0 - 1.0) / 0.02, 1e-15);
  EXPECT_NEAR(s.kinetic_translational, 0.5 * mass * (4 * 4.0 + 1.0), 1e-18);
}

TEST(MeasureFlow, CountsMassCrossingTheSeam) {
  // Three bodies falling through z = 0 within the interval, one rising through it.
  std::vector<BodyState> bodies;
  for (int k = 0; k < 3; ++k) bodies.push_back(body({-4e-3 + 3e-3 * k, 0, 0.2e-3}, {0, 0, -1.0}));
  bodies.push_back(body({5e-3, 0, 0.0199}, {0, 0, 1.0}));
  Simulation sim(testing::open_space(bodies));
  const std::vector<int> before = sim.images();
  sim.advance(1000);  // 0.6 ms: 0.6 mm of travel
  const FlowSample s = measure_flow(sim, 4, before, 0);
  EXPECT_NEAR(s.seam_flux, sim.derived().particle_mass * (3 - 1) / sim.time(), 1e-12);
}

TEST(FlowStatistics, MeansAndSpreadAfterTheSettleTime) {
  FlowStatistics stats(1.0, JamCriterion{}, true);
  const double fluxes[] = {9.0, 9.0, 1.0, 2.0, 3.0};
  for (int k = 0; k < 5; ++k) {
    FlowSample s;
    s.time = 0.5 * k;  // the first two are before the settle time
    s.mass_flux = s.mass_flux_z0 = fluxes[k];
    s.mean_axial_velocity = 1.0;
    EXPECT_TRUE(stats.on_sample(s));
  }
  EXPECT_EQ(stats.samples(), 3);
  EXPECT_DOUBLE_EQ(stats.mean_mass_flux(), 2.0);
  EXPECT_DOUBLE_EQ(stats.mean_mass_flux_z0(), 2.0);
  EXPECT_DOUBLE_EQ(stats.std_mass_flux_z0(), 1.0);
  EXPECT_FALSE(stats.jammed());
}

TEST(FlowStatistics, JamIsDeclaredAfterTheQuietDuration) {
  FlowStatistics stats(0.0, JamCriterion{1e-3, 0.5, true}, true);
  auto sample = [&](double t, double v) {
    FlowSample s;
    s.time = t;
    s.mean_axial_velocity = v;
    return stats.on_sample(s);
  };
  EXPECT_TRUE(sample(0.0, 0.5));
  EXPECT_TRUE(sample(0.1, 0.0005));  // quiet from here
  EXPECT_TRUE(sample(0.3, 0.002));   // moving again: the clock restarts
  EXPECT_TRUE(sample(0.4, 0.0));
  EXPECT_TRUE(sample(0.8, 0.0));
  EXPECT_FALSE(sample(0.9, 0.0));    // 0.5 s quiet: jammed since 0.4 s, the run stops
  EXPECT_TRUE(stats.jammed());
  EXPECT_DOUBLE_EQ(*stats.jam_time(), 0.4);
}

class Recorder : public Observer {
 public:
  explicit Recorder(std::int64_t every) : every_(every) {}
  std::int64_t interval() const override { return every_; }
  void start(const Simulation&) override { ++starts; }
  bool observe(const Simulation& sim) override {
    steps.push_back(sim.step());
    beads.push_back(sim.wall().beads.size());
    return true;
  }
  void finish(const Simulation& sim) override { final_step = sim.step(); }
  std::int64_t every_;
  int starts = 0;
  std::int64_t final_step = -1;
  std::vector<std::int64_t> steps;
  std::vector<std::size_t> beads;
};

TEST(Run, StartupTextureIsRemovedAndTheDiameterRestored) {
  SceneSpec s;
  s.pipe_diameter = 4.2e-3;
  s.pipe_length = 0.025;
  s.count = 30;
  s.timestep = 6e-7;
  s.duration = 600 * 6e-7;
  s.startup_duration = 300 * 6e-7;
  s.startup_texture.kind = TextureKind::helix;
  s.startup_texture.wavelength = 0.025;
  Simulation sim(s);
  EXPECT_EQ(sim.wall().beads.size(), 44u);
  EXPECT_GT(sim.wall().diameter, 4.2e-3);
  Recorder every_hundred(100);
  run(sim, {&every_hundred});
  EXPECT_EQ(every_hundred.starts, 1);
  EXPECT_EQ(every_hundred.steps, (std::vector<std::int64_t>{0, 100, 200, 300, 400, 500, 600}));
  EXPECT_EQ(every_hundred.beads, (std::vector<std::size_t>{44, 44, 44, 0, 0, 0, 0}));
  EXPECT_EQ(every_hundred.final_step, 600);
  EXPECT_EQ(sim.wall().diameter, 4.2e-3);
  EXPECT_FALSE(sim.effects().beads);
}

TEST(Run, TheLastStateIsObservedWhenItFallsBetweenIntervals) {
  SceneSpec s = testing::open_space({testing::body({0, 0, 0.01}, {1, 0, 0})});
  s.duration = 250 * 6e-7;
  Simulation sim(s);
  Recorder every_hundred(100);
  run(sim, {&every_hundred});
  EXPECT_EQ(every_hundred.steps, (std::vector<std::int64_t>{0, 100, 200, 250}));
}

}  // namespace
}  // namespace pipeflow::dem
