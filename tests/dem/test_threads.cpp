// Threads change no bit of a run: the pair forces are kept with their pairs and each body sums its own
// in one fixed order, and sums over bodies are taken chunk by chunk (dem/contact_kernels.h,
// dem/integration.h). Run with more threads than the machine has cores, which changes nothing either.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "dem/errors.h"
#include "scenes.h"

namespace pipeflow::dem {
namespace {

// A dense, textured, rough packing of some hundred spheres, over several chunks of bodies: pairs,
// the wall and the beads all in contact, the neighbour list and the bead lists rebuilt on the way.
SceneSpec dense_helix_packing() {
  SceneSpec s;
  s.pipe_diameter = 3.5 * 1.2e-3;
  s.pipe_length = 0.1;
  s.count = 380;  // Vf = 0.25
  s.radial_speed = 0.5;
  s.duration = 1;
  s.texture.kind = TextureKind::helix;
  s.texture.wavelength = 0.025;
  return s;
}

void expect_same_state(const Simulation& a, const Simulation& b) {
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(a.step(), b.step());
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a.positions()[i], b.positions()[i]) << "body " << i << " at step " << a.step();
    ASSERT_EQ(a.velocities()[i], b.velocities()[i]) << "body " << i;
    ASSERT_EQ(a.angular_velocities()[i], b.angular_velocities()[i]) << "body " << i;
    ASSERT_EQ(a.forces()[i], b.forces()[i]) << "body " << i;
    ASSERT_EQ(a.torques()[i], b.torques()[i]) << "body " << i;
    ASSERT_EQ(a.images()[i], b.images()[i]) << "body " << i;
  }
  EXPECT_EQ(a.max_overlap(), b.max_overlap());
  EXPECT_EQ(a.gravity_work(), b.gravity_work());
  EXPECT_EQ(a.neighbor_rebuilds(), b.neighbor_rebuilds());
}

TEST(Threads, AnyNumberOfThreadsGivesTheSameTrajectoryToTheBit) {
  const SceneSpec scene = dense_helix_packing();
  Simulation serial(scene);
  ASSERT_GT(serial.size(), 4u * 64) << "several of the chunks of 64 bodies that threads share out";
  for (const int threads : {2, 3}) {
    Simulation threaded(scene);
    threaded.set_threads(threads);
    EXPECT_EQ(threaded.threads(), threads);
    Simulation reference(scene);
    for (int block = 0; block < 4; ++block) {
      reference.advance(1500);
      threaded.advance(1500);
      expect_same_state(reference, threaded);
      if (HasFatalFailure()) return;
    }
  }
  // Not a vacuous comparison: the run had contacts of every kind and rebuilt its lists.
  serial.advance(6000);
  EXPECT_GT(serial.max_overlap(), 0);
  EXPECT_GT(serial.elastic_energy(), 0);
  EXPECT_GT(serial.neighbor_rebuilds(), 2);
  double torque = 0;
  for (const auto& t : serial.torques()) torque += t.norm();
  EXPECT_GT(torque, 0);
}

TEST(Threads, AnInstabilityStopsTheRunAtTheSameStepAndBodyOnAnyNumberOfThreads) {
  // 300 m/s impacts, beyond any overlap limit; and a NaN velocity, caught by the drift pass.
  const SceneSpec impact = testing::open_space(
      {testing::body({0, 0, 0.01}), testing::body({-3e-3, 0, 0.01}, {150, 0, 0}),
       testing::body({3e-3, 0, 0.01}, {-150, 0, 0})});
  const SceneSpec not_finite =
      testing::open_space({testing::body({0, 0, 0.01}), testing::body({1e-3, 1e-3, 0.01}, {0, std::nan(""), 0})});
  for (const SceneSpec& scene : {impact, not_finite}) {
    const auto failure = [&](int threads) {
      Simulation sim(scene);
      sim.set_threads(threads);
      try {
        sim.advance(1000);
      } catch (const InstabilityError& e) {
        return std::pair(e.time(), e.body());
      }
      return std::pair(-1.0, -1L);
    };
    const auto serial = failure(1);
    EXPECT_GE(serial.first, 0) << "the run must fail";
    EXPECT_EQ(failure(3), serial);
  }
}

// A run stopped by an overlap keeps the state of the evaluation that found it, not one drift later: the
// overlap of its bodies as they stand is the one reported.
TEST(Threads, AnOverlapFailureLeavesTheStateThatFailed) {
  const SceneSpec impact = testing::open_space(
      {testing::body({0, 0, 0.01}), testing::body({-3e-3, 0, 0.01}, {150, 0, 0}),
       testing::body({3e-3, 0, 0.01}, {-150, 0, 0})});
  for (const int threads : {1, 3}) {
    Simulation sim(impact);
    sim.set_threads(threads);
    EXPECT_THROW(sim.advance(1000), InstabilityError);
    double largest = 0;
    for (std::size_t i = 0; i < sim.size(); ++i)
      for (std::size_t j = i + 1; j < sim.size(); ++j)
        largest = std::max(largest, 2 * testing::kRadius - (sim.positions()[i] - sim.positions()[j]).norm());
    EXPECT_NEAR(largest / testing::kRadius, sim.max_overlap(), 1e-9) << threads << " threads";
  }
}

TEST(Threads, FewerThanOneIsRefused) {
  Simulation sim(dense_helix_packing());
  EXPECT_THROW(sim.set_threads(0), ConfigError);
  EXPECT_EQ(sim.threads(), 1);
}

}  // namespace
}  // namespace pipeflow::dem
