// Parameter self-checks against docs/physics.md §4.4, §7 and §12.4.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "dem/contact_params.h"
#include "dem/errors.h"
#include "dem/limits.h"
#include "dem/restitution.h"
#include "dem/scene_spec.h"
#include "dem/simulation.h"

namespace pipeflow::dem {
namespace {

constexpr double kR = 0.6e-3;

double sphere_mass() { return 4.0 / 3.0 * M_PI * kR * kR * kR * 2650; }

TEST(Parameters, PadeReproducesTheTargetAndTheTableOfVStar) {
  EXPECT_NEAR(pade_restitution(0.8355466), 0.5, 1e-6);
  const std::pair<double, double> table[] = {{0.9, 0.304693}, {0.8, 0.448483}, {0.7, 0.575252}, {0.6, 0.701010},
                                             {0.5, 0.8355466}, {0.4, 0.989838}, {0.3, 1.182112}};
  for (auto [e, v_star] : table) EXPECT_NEAR(pade_v_star(e), v_star, 2e-6) << "e = " << e;
  EXPECT_NEAR(restitution_beta(0.5, 1.0, true), 0.6981381, 1e-6);
}

TEST(Calibration, EquationOfMotionReproducesTheTableOfHeadOnCollisions) {
  // docs/physics.md §12.1, "e, equation of motion", with the clip: v* = beta^(1/2) v^(1/10).
  const std::pair<double, double> table[] = {{0.01, 0.73848}, {0.1, 0.62927}, {1.0, 0.49996}, {10.0, 0.36464}};
  for (auto [v, e] : table)
    EXPECT_NEAR(hertz_restitution(NormalDamping::viscoelastic, 0.6981381 * std::pow(v, 0.2), true), e, 2e-5)
        << "v = " << v;
}

TEST(Calibration, LiggghtsDampingGivesItsRestitutionOnlyWithoutTheClip) {
  // LIGGGHTS' `model hertz`: b = sqrt(5) |beta_L|, beta_L = ln e / sqrt(ln^2 e + pi^2) (docs/physics.md §11.7).
  auto liggghts_b = [](double e) { return std::sqrt(5.0) * -std::log(e) / std::hypot(std::log(e), M_PI); };
  for (double e : {0.1, 0.5, 0.9})
    EXPECT_NEAR(hertz_restitution(NormalDamping::constant_restitution, liggghts_b(e), false), e, 2e-5) << "e = " << e;
  // `limitForce on`: the bodies part early and keep more energy.
  EXPECT_NEAR(hertz_restitution(NormalDamping::constant_restitution, liggghts_b(0.5), true), 0.5503, 1e-4);
  EXPECT_NEAR(hertz_restitution(NormalDamping::constant_restitution, liggghts_b(0.9), true), 0.9020, 1e-4);
}

TEST(Calibration, DampingInvertsTheRestitutionForEveryDampingAndClip) {
  for (NormalDamping damping : {NormalDamping::viscoelastic, NormalDamping::constant_restitution})
    for (bool clip : {true, false})
      for (double e : {limits::kMinCalibratedRestitution, 0.3, 0.5, 0.9, 0.99}) {
        const double b = hertz_damping(damping, e, clip);
        EXPECT_NEAR(hertz_restitution(damping, b, clip), e, 1e-8) << "e = " << e << ", clip " << clip;
      }
  EXPECT_THROW(hertz_damping(NormalDamping::constant_restitution, 0.5 * limits::kMinCalibratedRestitution, true),
               std::invalid_argument);
}

TEST(Parameters, PadeIsMonotonicSoTheInversionIsUnique) {
  double previous = pade_restitution(0);
  EXPECT_DOUBLE_EQ(previous, 1.0);
  for (double v = 0.01; v <= 40; v += 0.01) {
    const double e = pade_restitution(v);
    ASSERT_LT(e, previous) << "v* = " << v;
    previous = e;
  }
}

TEST(Parameters, ParticleParticleAndWallConstantsMatchThePaperToFourDigits) {
  const Material m;  // Table 1
  const double mass = sphere_mass();
  EXPECT_NEAR(mass, 2.397664e-6, 1e-12);
  const ContactParams pp = make_contact_params(m, kR, mass, kR, mass);
  const ContactParams pw = make_contact_params(m, kR, mass, 0, 0);
  EXPECT_NEAR(pp.rho_el, 1.225276e6, 1.0);
  EXPECT_NEAR(pw.rho_el, 1.732803e6, 1.0);
  EXPECT_NEAR(pp.a_n, 7.31240e-6, 1e-10);
  EXPECT_NEAR(pw.a_n, 8.39974e-6, 1e-10);
  EXPECT_NEAR(pp.a_t, 775.93, 0.01);
  EXPECT_NEAR(pw.a_t, 891.31, 0.01);
  EXPECT_NEAR(pp.a_t / pp.a_n, 1.061121e8, 1e2);
  EXPECT_NEAR(mindlin_modulus(m), 9.164223e7, 5.0);  // seven digits given
  EXPECT_NEAR(effective_modulus(m), 5.305603e7, 5.0);
  // The paper's choice of A_t makes the tangential damping equal the normal damping.
  EXPECT_NEAR(pp.damp_t, pp.damp_n, 1e-9 * pp.damp_n);
  // Eqn 5 at 1 m/s: 50.43 us (pp) and 57.93 us (pw).
  EXPECT_NEAR(collision_time(pp, 1.0), 50.43e-6, 0.01e-6);
  EXPECT_NEAR(collision_time(pw, 1.0), 57.93e-6, 0.01e-6);
}

TEST(Parameters, BeadContactsGetTheSameRestitutionCurve) {
  const Material m;
  const double mass = sphere_mass();
  // docs/physics.md §7: Df = 2.5 (ds = 0.3 mm) and Df = 3.5 (ds = 0.42 mm).
  const ContactParams pb25 = make_contact_params(m, kR, mass, 0.15e-3, 0);
  const ContactParams pb35 = make_contact_params(m, kR, mass, 0.21e-3, 0);
  EXPECT_NEAR(pb25.rho_el, 7.7493e5, 10);
  EXPECT_NEAR(pb25.a_n, 1.15894e-5, 1e-9);
  EXPECT_NEAR(pb25.a_t, 1229.77, 0.02);
  EXPECT_NEAR(pb35.a_n, 1.10032e-5, 1e-9);
  EXPECT_NEAR(collision_time(pb25, 1.0), 79.9e-6, 0.1e-6);
}

// A short pipe of D_f = 2.5 with a helix: the particle-bead constants derive() gives the kernels.
Derived textured(BeadDamping bead_damping, NormalDamping normal_damping) {
  SceneSpec s;
  s.count = 10;
  s.pipe_diameter = 3e-3;
  s.pipe_length = 0.023;
  s.duration = 0.01;
  s.texture.kind = TextureKind::helix;
  s.texture.wavelength = 0.023;
  s.material.bead_damping = bead_damping;
  s.material.normal_damping = normal_damping;
  return derive(s);
}

TEST(Parameters, BeadContactsHaveTheBeadsRadius) {
  // docs/physics.md §7, D_f = 2.5: R_eff = R r_s / (R + r_s) = 0.12 mm with r_s = 0.15 mm.
  const Derived d = textured(BeadDamping::same_restitution, NormalDamping::viscoelastic);
  EXPECT_NEAR(d.particle_bead.r_eff, 0.12e-3, 1e-12);
  EXPECT_NEAR(d.particle_bead.rho_el, 7.7493e5, 10);
  EXPECT_NEAR(d.particle_bead.a_n, 1.15894e-5, 1e-9);
}

TEST(Parameters, ParticleValuesGiveBeadContactsTheParticleParticleDamping) {
  const Derived viscoelastic = textured(BeadDamping::particle_values, NormalDamping::viscoelastic);
  EXPECT_NEAR(viscoelastic.particle_bead.a_n, 7.31240e-6, 1e-10);  // the pair's A_n of §4.4, not the wall's
  EXPECT_NEAR(viscoelastic.particle_bead.a_t, 775.93, 0.01);
  EXPECT_NEAR(viscoelastic.particle_bead.damp_n, 1.5 * 7.31240e-6 * 7.7493e5, 1e-4 * viscoelastic.particle_bead.damp_n);
  const Derived constant = textured(BeadDamping::particle_values, NormalDamping::constant_restitution);
  EXPECT_EQ(constant.particle_bead.damp_n, constant.particle_particle.damp_n);
  EXPECT_EQ(constant.particle_bead.damp_t, constant.particle_particle.damp_t);
  EXPECT_NE(constant.particle_bead.damp_n, constant.particle_wall.damp_n);
}

TEST(Parameters, ElasticMaterialHasNoDissipation) {
  Material m;
  m.restitution = 1.0;
  const ContactParams pp = make_contact_params(m, kR, sphere_mass(), kR, sphere_mass());
  EXPECT_EQ(pp.a_n, 0.0);
  EXPECT_EQ(pp.damp_n, 0.0);
  EXPECT_EQ(pp.damp_t, 0.0);
}

TEST(Parameters, DefaultTimestepIsThePapersAndTheLimitIsStated) {
  SceneSpec s;
  s.count = 10;
  s.pipe_length = 0.05;
  s.duration = 0.01;
  const Derived d = derive(s);
  EXPECT_NEAR(d.timestep, 6.0e-7, 0.01e-7);  // T_col(1 m/s) / 84 = 50.43 us / 84
  EXPECT_NEAR(d.max_timestep, 50.43e-6 / 30, 1e-9);
  s.timestep = 1.01 * d.max_timestep;
  EXPECT_THROW(derive(s), ConfigError);
  s.timestep = d.max_timestep;
  EXPECT_EQ(derive(s).timestep, d.max_timestep);
}

TEST(Parameters, TheCoreRefusesMoreParticlesThanItsLimit) {
  SceneSpec s;
  s.pipe_length = 0.05;
  s.duration = 0.01;
  s.count = static_cast<std::size_t>(limits::kMaxBodies);
  EXPECT_NO_THROW(derive(s));  // derive allocates nothing per particle
  s.count += 1;
  EXPECT_THROW(derive(s), ConfigError);
}

}  // namespace
}  // namespace pipeflow::dem
