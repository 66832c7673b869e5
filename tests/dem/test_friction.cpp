// Tangential model: sliding to rolling (docs/physics.md §12.3), the Coulomb bound on grazing impacts,
// Newton's third law and invariance under reordering.
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>

#include "dem/random.h"
#include "scenes.h"

namespace pipeflow::dem {
namespace {

using testing::body;
using testing::kRadius;

// A sphere resting on the wall at its static overlap, pressed on by gravity turned across the pipe,
// sliding along the axis at v0 with no spin.
SceneSpec sphere_on_wall(FrictionCap cap) {
  SceneSpec s;
  s.material.friction_cap = cap;
  s.pipe_diameter = 0.1;  // nearly flat under the sphere
  s.pipe_length = 1.0;
  s.duration = 1;
  s.timestep = 6e-7;
  s.gravity_direction = Eigen::Vector3d::UnitX();
  const Derived d = derive([&] { SceneSpec probe = s; probe.count = 1; return probe; }());
  const double static_overlap = std::pow(d.particle_mass * 9.81 / d.particle_wall.rho_el, 2.0 / 3.0);
  s.bodies = {body({0.05 - kRadius + static_overlap, 0, 0.5}, {0, 0, 1.0})};
  return s;
}

TEST(SlidingToRolling, EndsRollingAtFiveSeventhsOfTheInitialSpeed) {
  Simulation sim(sphere_on_wall(FrictionCap::total));
  double rolling_since = -1;
  while (sim.time() < 0.08) {
    sim.advance(100);
    const double v = sim.velocities()[0].z();
    const double rim = kRadius * sim.angular_velocities()[0].norm();
    if (rolling_since < 0 && std::abs(v - rim) < 1e-3) rolling_since = sim.time();
  }
  // Rigid-body theory: v = 5/7 v0 after t = 2 v0 / (7 mu g) = 58.25 ms.
  EXPECT_NEAR(sim.velocities()[0].z(), 5.0 / 7.0, 0.001 * 5.0 / 7.0);
  EXPECT_NEAR(kRadius * sim.angular_velocities()[0].norm(), 5.0 / 7.0, 0.002 * 5.0 / 7.0);
  EXPECT_NEAR(rolling_since, 0.05825, 0.01 * 0.05825);
  // The sphere rolls in the plane of the wall: spin about y only.
  EXPECT_NEAR(sim.angular_velocities()[0].x(), 0, 1e-6);
  EXPECT_NEAR(sim.angular_velocities()[0].z(), 0, 1e-6);
}

TEST(SlidingToRolling, SpringCapReachesTheSameRollingSpeed) {
  Simulation sim(sphere_on_wall(FrictionCap::spring));
  sim.advance(static_cast<std::int64_t>(0.08 / 6e-7));
  EXPECT_NEAR(sim.velocities()[0].z(), 5.0 / 7.0, 0.001 * 5.0 / 7.0);
}

// An oblique impact on the wall: normal speed 1 m/s, tangential 5 m/s (docs/physics.md §5).
double tangential_over_normal_impulse(FrictionCap cap, double timestep = 1e-7) {
  SceneSpec s = testing::open_space({}, timestep);
  s.material.friction_cap = cap;
  const double x = 0.5 * s.pipe_diameter - kRadius;
  s.bodies = {body({x, 0, 0.01}, {1.0, 0, 5.0})};
  Simulation sim(s);
  bool touched = false;
  while (true) {
    sim.advance(1);
    const bool force = sim.forces()[0].squaredNorm() > 0;
    touched = touched || force;
    if (touched && !force) break;
  }
  const Eigen::Vector3d dv = sim.velocities()[0] - Eigen::Vector3d(1.0, 0, 5.0);
  return std::abs(dv.z()) / std::abs(dv.x());
}

TEST(GrazingImpact, CapOnTotalKeepsTheTangentialImpulseWithinCoulomb) {
  // Sliding throughout: the tangential impulse is exactly mu times the normal impulse.
  EXPECT_NEAR(tangential_over_normal_impulse(FrictionCap::total), 0.5, 1e-4);
}

TEST(GrazingImpact, CapOnSpringExceedsCoulombByTheUncappedDamping) {
  // Stock LIGGGHTS rule: 4 % above mu, from the uncapped damping at the start of the impact
  // (docs/physics.md §5; measured 0.5205 at this step).
  EXPECT_NEAR(tangential_over_normal_impulse(FrictionCap::spring), 0.52, 0.004);
}

TEST(GrazingImpact, CapOnSpringExceedsCoulombLessAtTheDefaultStep) {
  // The uncapped damping acts in the first steps of the impact only, so a coarser step sees less of
  // it: 0.5208 as dt -> 0 (4.2 % above mu; 0.5209 at 3 ns) but 0.5135 (2.7 %) at the default step of a
  // scene with pairs, T_col/84 = 6.004e-7 s (README, docs/physics.md §5).
  const double default_step = derive([] {
                                SceneSpec s = testing::open_space({});
                                s.timestep.reset();
                                s.count = 2;
                                return s;
                              }()).timestep;
  EXPECT_NEAR(default_step, 6.004e-7, 1e-10);
  EXPECT_NEAR(tangential_over_normal_impulse(FrictionCap::spring, default_step), 0.5135, 0.0005);
  EXPECT_NEAR(tangential_over_normal_impulse(FrictionCap::total, default_step), 0.5, 1e-4);
}

// A frictional cluster far from the wall, without gravity.
std::vector<BodyState> cluster(int count, std::uint64_t seed) {
  Random random(seed, RandomStream::placement);
  std::vector<BodyState> bodies;
  while (static_cast<int>(bodies.size()) < count) {
    const Eigen::Vector3d p(random.uniform(-2e-3, 2e-3), random.uniform(-2e-3, 2e-3), random.uniform(8e-3, 12e-3));
    bool clear = true;
    for (const BodyState& b : bodies) clear = clear && (b.position - p).norm() > 2 * kRadius;
    if (!clear) continue;
    bodies.push_back(body(p, {random.uniform(-0.5, 0.5), random.uniform(-0.5, 0.5), random.uniform(-0.5, 0.5)},
                          {random.uniform(-500, 500), random.uniform(-500, 500), random.uniform(-500, 500)}));
  }
  return bodies;
}

TEST(NewtonsThirdLaw, ClusterConservesMomentumAndAxialAngularMomentum) {
  Simulation sim(testing::open_space(cluster(40, 3)));
  const Derived& d = sim.derived();
  auto momentum = [&] {
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    for (const auto& v : sim.velocities()) p += d.particle_mass * v;
    return p;
  };
  auto axial_angular_momentum = [&] {
    double l = 0;
    for (std::size_t i = 0; i < sim.size(); ++i) {
      const auto& x = sim.positions()[i];
      const auto& v = sim.velocities()[i];
      l += d.particle_mass * (x.x() * v.y() - x.y() * v.x()) + d.particle_inertia * sim.angular_velocities()[i].z();
    }
    return l;
  };
  const Eigen::Vector3d p0 = momentum();
  const double l0 = axial_angular_momentum();
  const double p_scale = d.particle_mass * 0.5 * sim.size();
  const double l_scale = p_scale * 2e-3;
  sim.advance(20000);  // 12 ms: many collisions, none with the wall
  EXPECT_LT((momentum() - p0).norm(), 1e-12 * p_scale);
  EXPECT_NEAR(axial_angular_momentum(), l0, 1e-10 * l_scale);
}

TEST(Reordering, PermutedBodiesFollowTheSameTrajectories) {
  const std::vector<BodyState> bodies = cluster(40, 5);
  std::vector<int> order(bodies.size());
  std::iota(order.begin(), order.end(), 0);
  std::reverse(order.begin(), order.end());
  std::rotate(order.begin(), order.begin() + 7, order.end());
  std::vector<BodyState> permuted;
  for (int k : order) permuted.push_back(bodies[k]);

  Simulation a(testing::open_space(bodies));
  Simulation b(testing::open_space(permuted));
  a.advance(5000);
  b.advance(5000);
  for (std::size_t k = 0; k < order.size(); ++k) {
    EXPECT_LT((a.positions()[order[k]] - b.positions()[k]).norm(), 1e-12) << "body " << order[k];
    EXPECT_LT((a.velocities()[order[k]] - b.velocities()[k]).norm(), 1e-9) << "body " << order[k];
  }
}

}  // namespace
}  // namespace pipeflow::dem
