// Head-on collisions against docs/physics.md §12.1 (viscoelastic) and §12.2 (elastic limit).
#include <gtest/gtest.h>

#include <cmath>
#include <ostream>

#include "dem/restitution.h"
#include "dem/texture.h"
#include "scenes.h"

namespace pipeflow::dem {
namespace {

using testing::CollisionResult;

struct ImpactCase {
  double speed;        // m/s
  double restitution;  // exact ODE, docs/physics.md §12.1
  double time_pp;      // us
  double time_pw;      // us
  double compression;  // um, particle-particle
};

class HeadOn : public ::testing::TestWithParam<ImpactCase> {};

// dt = 1e-7 s resolves every collision of the table with > 250 steps.
constexpr double kFineStep = 1e-7;

TEST_P(HeadOn, ParticleParticleMatchesTheViscoelasticTable) {
  const ImpactCase c = GetParam();
  const CollisionResult r = testing::head_on_pair(testing::open_space({}, kFineStep), c.speed);
  EXPECT_NEAR(r.restitution, c.restitution, 1e-3);
  EXPECT_NEAR(r.contact_time, c.time_pp * 1e-6, 0.005 * c.time_pp * 1e-6 + 2 * kFineStep);
  EXPECT_NEAR(r.max_compression, c.compression * 1e-6, 0.005 * c.compression * 1e-6);
}

TEST_P(HeadOn, ParticleWallMatchesTheViscoelasticTable) {
  const ImpactCase c = GetParam();
  const CollisionResult r = testing::wall_impact(testing::open_space({}, kFineStep), c.speed);
  // Both contact types use the same beta, so the same restitution curve.
  EXPECT_NEAR(r.restitution, c.restitution, 1e-3);
  EXPECT_NEAR(r.contact_time, c.time_pw * 1e-6, 0.005 * c.time_pw * 1e-6 + 2 * kFineStep);
}

INSTANTIATE_TEST_SUITE_P(Speeds, HeadOn,
                         ::testing::Values(ImpactCase{0.01, 0.73848, 120.7, 138.7, 0.384},
                                           ImpactCase{0.1, 0.62927, 74.16, 85.18, 2.278},
                                           ImpactCase{0.3, 0.56941, 58.54, 67.24, 5.283},
                                           ImpactCase{0.5, 0.54032, 52.39, 60.18, 7.795},
                                           ImpactCase{1.0, 0.49996, 45.02, 51.71, 13.18},
                                           ImpactCase{2.0, 0.45902, 38.63, 44.37, 22.23},
                                           ImpactCase{5.0, 0.40489, 31.49, 36.17, 44.15},
                                           ImpactCase{10.0, 0.36464, 26.92, 30.93, 73.91}));

TEST(HeadOnAtThePapersStep, RestitutionAtOneMeterPerSecond) {
  // Velocity Verlet with the half-step velocity in the damping: 0.49955 (pp), 0.49956 (pw).
  const CollisionResult pp = testing::head_on_pair(testing::open_space({}), 1.0);
  const CollisionResult pw = testing::wall_impact(testing::open_space({}), 1.0);
  EXPECT_NEAR(pp.restitution, 0.49996, 1e-3);
  EXPECT_NEAR(pw.restitution, 0.49996, 1e-3);
}

TEST(HeadOnAtThePapersStep, RestitutionFallsWithImpactSpeed) {
  double previous = 1.0;
  for (double v : {0.001, 0.01, 0.1, 1.0, 10.0}) {
    const double e = testing::head_on_pair(testing::open_space({}), v).restitution;
    EXPECT_LT(e, previous) << "v = " << v;
    previous = e;
  }
}

// Every combination of damping and clip gives the documented restitution: constant-restitution damping
// e = restitution at every speed, viscoelastic damping e = restitution at restitution_speed (2 m/s here,
// so that beta's v^(1/5) is tested) and the equation of motion's e(v) elsewhere. In units of the impact
// speed and of (M_eff v^2 / rho_el)^(2/5) the head-on equation of each is that of hertz_restitution, and
// its calibration is accurate to 2e-5 (1e-4 for the Padé approximant, docs/physics.md §4). Velocity Verlet
// adds a first-order error, the damping seeing the half-step velocity: below 0.075 dt / T_col (eqn 5, that
// contact type, that speed) over 0.01-10 m/s and dt = 25-100 ns, so 0.1 dt / T_col bounds it.
struct DampingCase {
  NormalDamping damping;
  bool clip;
  double restitution;
};

void PrintTo(const DampingCase& c, std::ostream* out) {
  *out << (c.damping == NormalDamping::viscoelastic ? "viscoelastic" : "constant restitution")
       << (c.clip ? " with the clip" : " without the clip") << ", e = " << c.restitution;
}

class CalibratedRestitution : public ::testing::TestWithParam<DampingCase> {};

TEST_P(CalibratedRestitution, HoldsAtEverySpeedForPairsAndTheWall) {
  constexpr double kStep = 2.5e-8, kRestitutionSpeed = 2.0;
  const DampingCase c = GetParam();
  SceneSpec s = testing::open_space({}, kStep);
  s.material.restitution = c.restitution;
  s.material.restitution_speed = kRestitutionSpeed;
  s.material.normal_damping = c.damping;
  s.material.normal_force_clip = c.clip;
  s.material.friction = 0;
  const Derived d = derive([&] { SceneSpec p = s; p.count = 2; return p; }());
  const double calibration = c.damping == NormalDamping::viscoelastic && c.clip ? 1e-4 : 2e-5;
  auto expected = [&](double v) {
    if (c.damping == NormalDamping::constant_restitution || v == kRestitutionSpeed) return c.restitution;
    return hertz_restitution(c.damping, d.restitution_beta * std::pow(v, 0.2), c.clip);
  };
  for (double v : {0.01, 0.1, 1.0, kRestitutionSpeed, 10.0}) {
    EXPECT_NEAR(testing::head_on_pair(s, v).restitution, expected(v),
                calibration + 0.1 * kStep / collision_time(d.particle_particle, v))
        << "v = " << v;
    EXPECT_NEAR(testing::wall_impact(s, v).restitution, expected(v),
                calibration + 0.1 * kStep / collision_time(d.particle_wall, v))
        << "v = " << v;
  }
}

INSTANTIATE_TEST_SUITE_P(
    DampingAndClip, CalibratedRestitution,
    ::testing::Values(DampingCase{NormalDamping::constant_restitution, true, 0.5},
                      DampingCase{NormalDamping::constant_restitution, true, 0.9},
                      DampingCase{NormalDamping::constant_restitution, false, 0.5},
                      DampingCase{NormalDamping::constant_restitution, false, 0.9},
                      DampingCase{NormalDamping::viscoelastic, true, 0.5},
                      DampingCase{NormalDamping::viscoelastic, true, 0.9},
                      DampingCase{NormalDamping::viscoelastic, false, 0.5},
                      DampingCase{NormalDamping::viscoelastic, false, 0.9}));

// A grain hitting a bead of D_f = 2.5 (d_s = 0.3 mm, docs/physics.md §7) head-on at 1 m/s. The one bead
// sits at z = 0, on the seam of a periodic wall: the grain meets its image at z = L from below, so the
// bead candidates must wrap around the seam. The bead keeps the particles' beta (SAME_RESTITUTION), so
// the restitution is that of §12.1, and the contact time scales with T_col, eqn 5: 45.02 us for pairs
// times 79.9 / 50.43 (§7, §4.5) = 71.33 us.
TEST(BeadImpact, MatchesTheBeadRowAcrossTheSeam) {
  constexpr double kSpeed = 1.0, kBeadRadius = 0.15e-3;
  SceneSpec s = testing::open_space({}, kFineStep);
  s.pipe_diameter = 3e-3;
  s.texture.kind = TextureKind::rings;
  s.texture.wavelength = s.pipe_length;
  s.texture.beads_per_wavelength = 1;
  const WallGeometry wall = make_wall(s.texture, s.pipe_diameter, s.pipe_length, s.seed);
  ASSERT_EQ(wall.beads.size(), 1u);
  ASSERT_NEAR(wall.bead_diameter, 2 * kBeadRadius, 1e-15);
  ASSERT_TRUE(wall.periodic);
  // From the bead's image 20 degrees below the seam and inwards, clear of the cylinder.
  const double angle = 20 * M_PI / 180;
  const Eigen::Vector3d normal(-std::cos(angle), 0, -std::sin(angle));  // from the bead to the grain
  const Eigen::Vector3d image = wall.beads[0] + Eigen::Vector3d(0, 0, s.pipe_length);
  s.bodies = {testing::body(image + (testing::kRadius + kBeadRadius) * normal, -kSpeed * normal)};
  Simulation sim(s);
  const CollisionResult r = testing::collide(sim, normal, kSpeed);
  EXPECT_NEAR(r.restitution, 0.49996, 1e-3);
  const double contact_time = 45.02e-6 * 79.9 / 50.43;
  EXPECT_NEAR(r.contact_time, contact_time, 0.005 * contact_time + 2 * kFineStep);
}

SceneSpec elastic(double timestep) {
  SceneSpec s = testing::open_space({}, timestep);
  s.material.restitution = 1.0;
  s.material.friction = 0.0;
  return s;
}

TEST(ElasticLimit, ConservesEnergyWithTheHertzContactTimeAndCompression) {
  const CollisionResult pp = testing::head_on_pair(elastic(kFineStep), 1.0);
  const CollisionResult pw = testing::wall_impact(elastic(kFineStep), 1.0);
  EXPECT_NEAR(pp.restitution, 1.0, 1e-4);
  EXPECT_NEAR(pw.restitution, 1.0, 1e-4);
  // 3.2181 (M_eff / rho_el)^(2/5) v^(-1/5).
  EXPECT_NEAR(pp.contact_time, 50.56e-6, 0.2e-6);
  EXPECT_NEAR(pw.contact_time, 58.08e-6, 0.2e-6);
  // (5 M_eff v^2 / (4 rho_el))^(2/5).
  EXPECT_NEAR(pp.max_compression, 17.18e-6, 0.02e-6);
  EXPECT_NEAR(pw.max_compression, 19.73e-6, 0.02e-6);
  // Kinetic plus elastic energy stays constant through the contact (velocity Verlet: O(dt^2)).
  EXPECT_LT(pp.max_energy_error, 1e-4);
  EXPECT_LT(pw.max_energy_error, 1e-4);
}

TEST(ElasticLimit, RestitutionIsOneAtThePapersStep) {
  EXPECT_NEAR(testing::head_on_pair(elastic(6e-7), 1.0).restitution, 1.0, 1e-4);
  EXPECT_NEAR(testing::wall_impact(elastic(6e-7), 1.0).restitution, 1.0, 1e-4);
}

TEST(ElasticLimit, ManyBodiesConserveEnergy) {
  // Frictionless elastic spheres rattling in a short pipe: no source, no sink.
  SceneSpec s;
  s.material.restitution = 1.0;
  s.material.friction = 0.0;
  s.gravity = 0;
  s.pipe_diameter = 4.8e-3;
  s.pipe_length = 0.02;
  s.count = 80;  // Vf = 0.2
  s.radial_speed = 1.0;
  s.duration = 1;
  Simulation sim(s);
  auto energy = [&] { return sim.kinetic_energy_translational() + sim.elastic_energy(); };
  const double e0 = energy();
  const std::int64_t rebuilds0 = sim.neighbor_rebuilds();
  for (int k = 0; k < 20; ++k) {
    sim.advance(1000);
    ASSERT_NEAR(energy(), e0, 2e-4 * e0) << "t = " << sim.time();
  }
  EXPECT_GT(sim.neighbor_rebuilds(), rebuilds0);  // bodies really moved among each other
}

}  // namespace
}  // namespace pipeflow::dem
