// Hard cases stay numerically stable, and numerical trouble is never silent.
#include <gtest/gtest.h>

#include "dem/errors.h"
#include "dem/measurements.h"
#include "scenes.h"

namespace pipeflow::dem {
namespace {

using testing::body;
using testing::kRadius;

TEST(HardCases, TenMetersPerSecondImpactsAtThePapersStep) {
  const auto pp = testing::head_on_pair(testing::open_space({}), 10.0);
  const auto pw = testing::wall_impact(testing::open_space({}), 10.0);
  // 45 steps per contact: within 0.002 of the exact restitution 0.36464 (measured 0.3635).
  EXPECT_NEAR(pp.restitution, 0.36464, 0.002);
  EXPECT_NEAR(pw.restitution, 0.36464, 0.002);
}

TEST(HardCases, ImpactsAtTheTimestepLimitStayStable) {
  SceneSpec s = testing::open_space({});
  s.timestep.reset();
  const double limit = derive([&] { SceneSpec p = s; p.count = 2; return p; }()).max_timestep;
  s.timestep = limit;
  // 17 steps per contact at 10 m/s: still within 0.003 of the exact restitution (measured 1.2e-3).
  for (auto [v, exact] : {std::pair{1.0, 0.49996}, std::pair{10.0, 0.36464}}) {
    EXPECT_NEAR(testing::head_on_pair(s, v).restitution, exact, 0.003) << v;
    EXPECT_NEAR(testing::wall_impact(s, v).restitution, exact, 0.003) << v;
  }
}

TEST(HardCases, ExtremeRestitutionsAreReproduced) {
  for (double e : {0.05, 0.99}) {
    SceneSpec s = testing::open_space({}, 1e-7);
    s.material.restitution = e;
    EXPECT_NEAR(testing::head_on_pair(s, 1.0).restitution, e, 0.002) << e;
    EXPECT_NEAR(testing::wall_impact(s, 1.0).restitution, e, 0.002) << e;
  }
}

// Steps one at a time and checks that kinetic plus elastic energy never rises above its start (no
// gravity, dissipative contacts); returns the largest overlap seen, in radii.
double expect_no_energy_gain(Simulation& sim, int steps) {
  auto energy = [&] { return sim.kinetic_energy_translational() + sim.kinetic_energy_rotational() + sim.elastic_energy(); };
  const double e0 = energy();
  double max_overlap = 0;
  for (int k = 0; k < steps; ++k) {
    sim.advance(1);
    max_overlap = std::max(max_overlap, sim.max_overlap());
    EXPECT_LE(energy(), e0 * (1 + 1e-6)) << "step " << k;
  }
  return max_overlap;
}

TEST(HardCases, GrazingContactsNeverGainEnergy) {
  // Impact parameters from 0.9 to 0.9999 of the contact distance, fast tangential motion and spin.
  for (double b : {0.9, 0.99, 0.999, 0.9999}) {
    SCOPED_TRACE(::testing::Message() << "impact parameter " << b);
    const double offset = 2 * kRadius * b;
    SceneSpec s = testing::open_space({body({-kRadius, -0.5 * offset, 0.01}, {2.0, 0, 0}, {0, 0, 3e3}),
                                       body({kRadius, 0.5 * offset, 0.01}, {-2.0, 0, 0})});
    Simulation sim(s);
    expect_no_energy_gain(sim, 400);
  }
}

TEST(HardCases, SqueezedBetweenABeadAndTheWall) {
  // A sphere driven into the corner of a bead and the wall at 2 m/s.
  SceneSpec s;
  s.pipe_diameter = 3e-3;
  s.pipe_length = 0.01;
  s.duration = 1;
  s.gravity = 0;
  s.texture.kind = TextureKind::line;
  s.texture.wavelength = 0.01;
  s.texture.beads_per_wavelength = 10;
  const WallGeometry wall = make_wall(s.texture, s.pipe_diameter, s.pipe_length, 1);
  const double rw = 0.5 * wall.diameter;
  s.bodies = {body({rw - kRadius - 0.1e-3, 0, wall.beads[3].z() + kRadius}, {2.0, 0, -1.0})};
  Simulation sim(s);
  EXPECT_GT(expect_no_energy_gain(sim, 2000), 0.005);  // it really hit
  EXPECT_LT(std::hypot(sim.positions()[0].x(), sim.positions()[0].y()), rw - kRadius);  // and came back
}

TEST(HardCases, DenseColumnRestingOnRingsStaysAtRest) {
  // A column falls onto one ring of beads that narrows the pipe below a particle diameter (a sieve),
  // and must come to rest on it and stay at rest.
  SceneSpec s;
  s.pipe_diameter = 3e-3;
  s.pipe_length = 0.1;
  s.count = 40;
  s.duration = 1;
  s.texture.kind = TextureKind::rings;
  s.texture.wavelength = 0.1;
  s.texture.bead_diameter_ratio = 0.7;
  const WallGeometry ring = make_wall(s.texture, s.pipe_diameter, s.pipe_length, 1);
  ASSERT_LT(ring.diameter - ring.bead_diameter, 2 * kRadius);  // the opening D' - ds: 1.11 mm
  Simulation sim(s);
  EnergyGuard guard;
  FlowSampler sampler(1000, 10, {&guard});
  auto run_for = [&](double seconds) {
    while (sim.time() < seconds) {
      sim.advance(1000);
      ASSERT_NO_THROW(sampler.observe(sim)) << "t = " << sim.time();
    }
  };
  run_for(0.3);  // falls at most 0.1 m and settles
  const double at_rest = 0.5 * sim.derived().particle_mass * 1e-6 * sim.size();  // every body at 1 mm/s
  EXPECT_LT(sim.kinetic_energy_translational(), at_rest);
  const std::vector<Eigen::Vector3d> rest = sim.positions();
  run_for(0.5);
  EXPECT_LT(sim.kinetic_energy_translational(), at_rest);
  double creep = 0;
  for (std::size_t i = 0; i < sim.size(); ++i) creep = std::max(creep, (sim.positions()[i] - rest[i]).norm());
  EXPECT_LT(creep, 0.01 * kRadius);
  // Nothing passed the ring at z = 0: no body crossed the seam.
  for (int image : sim.images()) EXPECT_EQ(image, 0);
}

SceneSpec packing(double diameter_ratio, double fill_fraction, double length) {
  SceneSpec s;
  s.pipe_diameter = diameter_ratio * 1.2e-3;
  s.pipe_length = length;
  s.count = static_cast<std::size_t>(std::lround(fill_fraction * 1.5 * diameter_ratio * diameter_ratio * length / 1.2e-3));
  s.duration = 1;
  return s;
}

void run_guarded(Simulation& sim, int samples, std::int64_t interval) {
  EnergyGuard guard;
  FlowSampler sampler(interval, 10, {&guard});
  for (int k = 0; k < samples; ++k) {
    sim.advance(interval);
    sampler.observe(sim);
  }
}

TEST(HardCases, NearJammingAtDf25) {
  Simulation sim(packing(2.5, 0.175, 0.05));
  ASSERT_NO_THROW(run_guarded(sim, 50, 1000));  // 30 ms
  EXPECT_LT(sim.max_overlap(), 0.1);
}

TEST(HardCases, DenseRandomPackingAtTheTimestepLimit) {
  SceneSpec s = packing(4.0, 0.25, 0.02);  // about the densest that random placement reaches here
  s.radial_speed = 1.0;
  s.timestep = derive(s).max_timestep;
  Simulation sim(s);
  ASSERT_NO_THROW(run_guarded(sim, 30, 500));
}

TEST(Instability, AnOverlapBeyondTheLimitNamesTheBodyAndTheTime) {
  SceneSpec s = testing::open_space({body({0, 0, 0.01}), body({-3e-3, 0, 0.01}, {150, 0, 0}),
                                     body({3e-3, 0, 0.01}, {-150, 0, 0})});
  Simulation sim(s);
  try {
    sim.advance(1000);
    FAIL() << "a 300 m/s impact must exceed the overlap limit";
  } catch (const InstabilityError& e) {
    EXPECT_GE(e.body(), 0);
    EXPECT_GT(e.time(), 0);
    EXPECT_NE(std::string(e.what()).find("overlap"), std::string::npos) << e.what();
  }
}

TEST(Instability, NonFinitePositionsStopTheRun) {
  SceneSpec s = testing::open_space({body({0, 0, 0.01}), body({1e-3, 1e-3, 0.01}, {0, std::nan(""), 0})});
  Simulation sim(s);
  try {
    sim.advance(10);
    FAIL() << "a NaN velocity must stop the run";
  } catch (const InstabilityError& e) {
    EXPECT_EQ(e.body(), 1);
    EXPECT_NE(std::string(e.what()).find("NaN"), std::string::npos) << e.what();
  }
}

TEST(Instability, EnergyFromNowhereStopsTheRun) {
  EnergyGuard guard(0.05);
  FlowSample s;
  s.kinetic_translational = 1.0;
  EXPECT_TRUE(guard.on_sample(s));
  s.time = 1;
  s.kinetic_translational = 2.0;
  s.gravity_work = 1.0;  // balanced by gravity: fine
  EXPECT_TRUE(guard.on_sample(s));
  s.time = 2;
  s.kinetic_translational = 0.5;  // dissipated: fine
  EXPECT_TRUE(guard.on_sample(s));
  s.time = 3;
  s.kinetic_translational = 2.0;  // 0.5 J above the lowest balance, from nowhere
  EXPECT_THROW(guard.on_sample(s), InstabilityError);
}

}  // namespace
}  // namespace pipeflow::dem
