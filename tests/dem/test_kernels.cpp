// A kernel specialised without an effect follows the same trajectory as the general kernel with that
// effect's parameter set to neutral: specialisation removes work, never physics.
#include <gtest/gtest.h>

#include "scenes.h"

namespace pipeflow::dem {
namespace {

// A short, textured pipe with a random packing: every kind of contact happens.
SceneSpec flow() {
  SceneSpec s;
  s.pipe_diameter = 3.6e-3;
  s.pipe_length = 0.03;
  s.count = 60;
  s.radial_speed = 0.5;
  s.duration = 1;
  s.texture.kind = TextureKind::helix;
  s.texture.wavelength = 0.01;
  return s;
}

void expect_same_trajectory(const SceneSpec& neutral, const Effects& general) {
  Simulation specialised(neutral);
  Simulation reference(neutral, general);
  ASSERT_FALSE(specialised.effects() == general);
  for (int k = 0; k < 5; ++k) {
    specialised.advance(2000);
    reference.advance(2000);
    for (std::size_t i = 0; i < specialised.size(); ++i) {
      ASSERT_EQ(specialised.positions()[i], reference.positions()[i]) << "body " << i << " at " << specialised.time();
      ASSERT_EQ(specialised.velocities()[i], reference.velocities()[i]) << "body " << i;
    }
  }
}

Effects all_effects(const SceneSpec& s) {
  Effects e;
  e.damping_model = s.material.normal_damping;
  e.friction_cap = s.material.friction_cap;
  return e;  // every effect on
}

TEST(Kernels, FrictionlessEqualsZeroFriction) {
  SceneSpec s = flow();
  s.material.friction = 0;
  expect_same_trajectory(s, all_effects(s));
}

TEST(Kernels, ElasticEqualsZeroDamping) {
  SceneSpec s = flow();
  s.material.restitution = 1.0;
  expect_same_trajectory(s, all_effects(s));
}

TEST(Kernels, WeightlessEqualsZeroGravity) {
  SceneSpec s = flow();
  s.gravity = 0;
  s.radial_speed = 2.0;
  expect_same_trajectory(s, all_effects(s));
}

TEST(Kernels, SmoothWallEqualsNoBeads) {
  SceneSpec s = flow();
  s.texture = {};
  expect_same_trajectory(s, all_effects(s));
}

TEST(Kernels, UnclippedEqualsClippedWithoutDamping) {
  SceneSpec s = flow();
  s.material.restitution = 1.0;
  s.material.normal_force_clip = false;  // without damping nothing can pull, so the clip is neutral
  Effects general = all_effects(s);
  general.normal_force_clip = false;
  expect_same_trajectory(s, general);
}

TEST(Kernels, TheSummaryNamesTheEffectsThatRan) {
  SceneSpec s = flow();
  s.material.friction = 0;
  s.material.restitution = 1.0;
  s.texture = {};
  Simulation sim(s);
  EXPECT_EQ(sim.effects().names(), (std::vector<std::string>{"hertz", "wall", "gravity"}));
  Simulation full(flow());
  EXPECT_EQ(full.effects().names(), (std::vector<std::string>{"hertz", "wall", "damping:viscoelastic",
                                                             "friction:cap_total", "rotation", "beads", "gravity"}));
}

TEST(Kernels, TheSummaryNamesTheClipOnlyWhenItIsOff) {
  SceneSpec s = flow();
  s.material.normal_damping = NormalDamping::constant_restitution;
  s.material.friction_cap = FrictionCap::spring;
  s.material.normal_force_clip = false;
  Simulation unclipped(s);
  EXPECT_EQ(unclipped.effects().names(),
            (std::vector<std::string>{"hertz", "wall", "damping:constant_restitution", "no_force_clip",
                                      "friction:cap_spring", "rotation", "beads", "gravity"}));
  s.material.restitution = 1.0;  // nothing left that could pull
  Simulation elastic(s);
  EXPECT_TRUE(elastic.effects().normal_force_clip);
  EXPECT_EQ(elastic.effects().names(),
            (std::vector<std::string>{"hertz", "wall", "friction:cap_spring", "rotation", "beads", "gravity"}));
}

}  // namespace
}  // namespace pipeflow::dem
