// The parts of pipeflow tradeoff that need no server: the settings, the scenes they give, and the
// comparison with the reference.
#include <gtest/gtest.h>

#include <cmath>

#include "scene/scene_file.h"
#include "scene/scene_preparation.h"
#include "tradeoff_study.h"

namespace pipeflow::client::tradeoff {
namespace {

v1::Scene flow_scene() {
  return scene::parse_scene("particles { fill_fraction: 0.15 } pipe { length: 0.01 } run { duration: 0.01 }",
                             "flow", false);
}

TEST(TradeoffSettings, StartWithTheReferenceAndChangeOneThingEach) {
  const std::vector<Setting> all = settings();
  ASSERT_GE(all.size(), 8u);
  EXPECT_FALSE(all[0].timestep_fraction || all[0].softening || all[0].neighbor_skin);
  for (std::size_t i = 1; i < all.size(); ++i)
    EXPECT_EQ(all[i].timestep_fraction.has_value() + all[i].softening.has_value() + all[i].neighbor_skin.has_value(), 1)
        << all[i].name;
}

TEST(TradeoffSettings, GiveValidScenesWithTheTimestepTheyName) {
  v1::Scene reference = flow_scene();
  reference.mutable_run()->set_timestep(5e-7);  // replaced by the settings that change the timestep
  const scene::PreparedScene prepared = scene::prepare_scene(reference);
  const double paper_timestep = scene::prepare_scene(flow_scene()).derived.timestep;
  for (const Setting& setting : settings()) {
    const v1::Scene scene = apply(setting, reference, prepared.resolved);
    const scene::PreparedScene p = scene::prepare_scene(scene);  // throws for an invalid scene
    if (setting.timestep_fraction)
      EXPECT_NEAR(p.derived.timestep, *setting.timestep_fraction * p.derived.collision_time, 1e-18) << setting.name;
    else if (setting.softening)  // T_col and with it the timestep grow as Y^(-2/5)
      EXPECT_NEAR(p.derived.timestep / paper_timestep, std::pow(*setting.softening, 0.4), 1e-9) << setting.name;
    else
      EXPECT_EQ(p.derived.timestep, 5e-7) << setting.name;
    if (setting.neighbor_skin) {
      EXPECT_EQ(p.resolved.run().neighbor_skin(), *setting.neighbor_skin);
    }

    for (const double restitution : {0.0, 1.0}) {
      const v1::Scene collision = head_on_collisions(scene, prepared.resolved.particles().diameter(), restitution);
      const scene::PreparedScene c = scene::prepare_scene(collision);  // pairs apart from each other and the wall
      EXPECT_EQ(c.spec.bodies.size(), 2u * kCollisionPairs);
      EXPECT_EQ(c.resolved.run().gravity(), 0);
      EXPECT_EQ(c.resolved.material().young_modulus(), p.resolved.material().young_modulus()) << setting.name;
      EXPECT_EQ(c.resolved.material().restitution(), restitution > 0 ? 1.0 : 0.5);
      // The gap closes at 1 m/s: the spheres approach at 0.5 m/s each.
      EXPECT_DOUBLE_EQ(c.resolved.particles().bodies(0).velocity().x() - c.resolved.particles().bodies(1).velocity().x(),
                       1.0);
      if (setting.timestep_fraction) {
        EXPECT_EQ(c.derived.timestep_rule, p.derived.timestep_rule);
      }
    }
  }
}

TEST(TradeoffRestitution, IsEachPairsSpeedOfSeparation) {
  // Two pairs, (-x body, +x body) each, after the collision: separating at 0.5 and 0.8 m/s.
  const std::vector<double> velocities{-0.25, 0, 0, 0.25, 0, 0, -0.4, 1, 2, 0.4, 3, 4};
  EXPECT_EQ(restitutions(velocities), (std::vector<double>{0.5, 0.8}));
}

v1::RunSummary run(double wall_time, double mass_flux, double sigma) {
  v1::RunSummary summary;
  summary.set_simulated_time(2);
  summary.set_wall_time(wall_time);
  summary.set_mass_flux(mass_flux);
  summary.set_mass_flux_z0_sigma(sigma);
  return summary;
}

Measured measured_setting(const std::string& name, std::vector<v1::RunSummary> runs, const std::string& failure,
                          std::vector<double> restitutions, std::vector<double> elastic_restitutions) {
  Measured m;
  m.setting.name = name;
  m.runs = std::move(runs);
  m.failure = failure;
  m.restitutions = std::move(restitutions);
  m.elastic_restitutions = std::move(elastic_restitutions);
  return m;
}

TEST(TradeoffComparison, RelativeErrorsAgainstTheReferenceAndTheCheapestWithinTolerance) {
  std::vector<Measured> measured{
      measured_setting("reference", {run(10, 1.0, 0.10), run(14, 1.2, 0.14)}, "", {0.5005, 0.4995}, {1, 1}),
      measured_setting("coarse", {run(4, 1.05, 0.11), run(6, 1.25, 0.13)}, "", {0.49, 0.495}, {0.99995, 1.00001}),
      measured_setting("coarsest", {run(2, 1.5, 0.2), run(2, 1.5, 0.2)}, "", {0.40, 0.45}, {0.995, 1}),
      measured_setting("unstable", {}, "j9 UNSTABLE: overlap", {0.45}, {1})};
  const Comparison c = compare(measured);
  ASSERT_EQ(c.settings.size(), 4u);

  const Compared& reference = c.settings[0];
  EXPECT_DOUBLE_EQ(*reference.cost, 6.0);  // mean of 10/2 and 14/2
  EXPECT_DOUBLE_EQ(reference.mass_flux->mean(), 1.1);
  EXPECT_NEAR(reference.mass_flux->standard_error(), 0.1, 1e-12);  // s = 0.1414, / sqrt(2)
  EXPECT_DOUBLE_EQ(*reference.restitution, 0.5);
  EXPECT_NEAR(*reference.restitution_error, 0.001, 1e-12);  // its own pairs' scatter
  EXPECT_EQ(*reference.energy_error, 0);
  EXPECT_EQ(*reference.mass_flux_error, 0);
  EXPECT_NEAR(*c.mass_flux_spread, 0.1 / 1.1, 1e-12);
  EXPECT_NEAR(*c.sigma_spread, 0.02 / 0.12, 1e-12);

  const Compared& coarse = c.settings[1];
  EXPECT_NEAR(*coarse.restitution_error, 0.02, 1e-12);  // the pair farthest from the reference's mean
  EXPECT_NEAR(*coarse.energy_error, 1 - 0.99995 * 0.99995, 1e-15);
  EXPECT_NEAR(*coarse.mass_flux_error, 1.15 / 1.1 - 1, 1e-12);
  EXPECT_NEAR(*coarse.sigma_error, 0, 1e-12);
  EXPECT_NEAR(coarse.largest_error(), 1.15 / 1.1 - 1, 1e-12);

  // A failed setting has no cost and cannot be chosen.
  EXPECT_FALSE(c.settings[3].cost);
  EXPECT_TRUE(std::isinf(c.settings[3].largest_error()));

  EXPECT_EQ(cheapest_within(c, 0.05)->measured->setting.name, "coarse");    // 0.045 within 5 %
  EXPECT_EQ(cheapest_within(c, 0.04)->measured->setting.name, "reference");  // only the reference
  EXPECT_EQ(cheapest_within(c, 1.0)->measured->setting.name, "coarsest");
  measured[0].restitutions.clear();  // nothing to compare e with: no setting is within any tolerance
  EXPECT_EQ(cheapest_within(compare(measured), 1.0), nullptr);
}

}  // namespace
}  // namespace pipeflow::client::tradeoff
