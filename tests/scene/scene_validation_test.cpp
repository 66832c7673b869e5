// Defaults, translation into dem::SceneSpec, and the rejection of every bad input with a message that
// names the field.
#include <google/protobuf/util/message_differencer.h>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <iomanip>
#include <sstream>

#include "scene/scene_defaults.h"
#include "scene/scene_file.h"
#include "scene/scene_preparation.h"
#include "support/test_support.h"

namespace pipeflow::scene {
namespace {

v1::Scene tiny_scene() { return parse_scene(testing::kTinyFlowScene, "tiny", false); }

TEST(SceneDefaults, AreTable1OfThePaper) {
  v1::Scene given;
  given.mutable_particles()->set_fill_fraction(0.15);
  given.mutable_run()->set_duration(1);
  const PreparedScene p = prepare_scene(given);
  const v1::Scene& s = p.resolved;
  EXPECT_EQ(s.seed(), 1u);
  EXPECT_DOUBLE_EQ(s.particles().diameter(), 1.2e-3);
  EXPECT_DOUBLE_EQ(s.particles().density(), 2650);
  EXPECT_DOUBLE_EQ(s.particles().radial_speed(), 0.01);
  EXPECT_DOUBLE_EQ(s.material().young_modulus(), 1e8);
  EXPECT_DOUBLE_EQ(s.material().poisson_ratio(), 0.24);
  EXPECT_DOUBLE_EQ(s.material().friction(), 0.5);
  EXPECT_DOUBLE_EQ(s.material().restitution(), 0.5);
  EXPECT_DOUBLE_EQ(s.material().restitution_speed(), 1.0);
  EXPECT_EQ(s.material().normal_damping(), v1::VISCOELASTIC);
  EXPECT_EQ(s.material().friction_cap(), v1::TOTAL);
  EXPECT_EQ(s.material().bead_damping(), v1::SAME_RESTITUTION);
  EXPECT_TRUE(s.material().has_normal_force_clip());
  EXPECT_TRUE(s.material().normal_force_clip());
  EXPECT_TRUE(p.spec.material.normal_force_clip);
  EXPECT_DOUBLE_EQ(s.pipe().diameter_ratio(), 4);
  EXPECT_DOUBLE_EQ(s.pipe().length(), 1.0);
  EXPECT_DOUBLE_EQ(s.run().gravity(), 9.81);
  EXPECT_DOUBLE_EQ(s.run().neighbor_skin(), 0.3);
  EXPECT_DOUBLE_EQ(s.run().max_overlap(), 0.75);
  EXPECT_DOUBLE_EQ(s.measure().sample_interval(), 1e-3);
  EXPECT_DOUBLE_EQ(s.measure().snapshot_interval(), 0);
  EXPECT_DOUBLE_EQ(s.measure().jam().speed(), 1e-3);
  EXPECT_DOUBLE_EQ(s.measure().jam().duration(), 0.5);
  // Defaults that follow from other fields come from the core: T_col(1 m/s)/84 is the paper's 6e-7 s.
  EXPECT_NEAR(s.run().timestep(), 6.0e-7, 0.01e-7);
  EXPECT_DOUBLE_EQ(s.run().timestep(), p.derived.timestep);
  EXPECT_EQ(s.measure().slabs(), 833u);  // round(L / d)
  EXPECT_DOUBLE_EQ(s.measure().settle_time(), 0);
  EXPECT_FALSE(given.particles().has_diameter());  // the given scene stays as given
}

TEST(SceneDefaults, TimestepFractionScalesTheCollisionTime) {
  v1::Scene given;
  given.mutable_particles()->set_fill_fraction(0.15);
  given.mutable_run()->set_duration(1);
  const PreparedScene paper = prepare_scene(given);
  given.mutable_run()->set_timestep_fraction(1.0 / 42);
  const PreparedScene coarse = prepare_scene(given);
  EXPECT_NEAR(coarse.resolved.run().timestep(), 2 * paper.resolved.run().timestep(), 1e-15 * paper.resolved.run().timestep());
  EXPECT_DOUBLE_EQ(coarse.derived.timestep, coarse.derived.collision_time / 42);
  EXPECT_EQ(coarse.derived.timestep_rule, "T_col(1 m/s)/42 of the stiffest contact type (eqn 5)");
  // The resolved scene runs again as it is: it holds the timestep, not both.
  EXPECT_FALSE(coarse.resolved.run().has_timestep_fraction());
  EXPECT_DOUBLE_EQ(prepare_scene(coarse.resolved).derived.timestep, coarse.derived.timestep);
  // A softer material allows a longer timestep: T_col grows as Y^(-2/5).
  given.mutable_run()->clear_timestep_fraction();
  given.mutable_material()->set_young_modulus(1e6);
  EXPECT_NEAR(prepare_scene(given).derived.timestep / paper.derived.timestep, std::pow(100.0, 0.4), 1e-9);
}

// What the server resolved at submission runs as it is: the same resolved scene, spec and derived values.
TEST(SceneDefaults, AResolvedSceneIsAFixedPoint) {
  v1::Scene given = tiny_scene();
  apply_override(given, "run.startup={duration: 0.001 texture {helix {wavelength: 0.005}}}");
  const PreparedScene first = prepare_scene(given);
  const PreparedScene again = prepare_resolved(given, first.resolved);
  EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(again.resolved, first.resolved));
  EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(again.given, given));
  EXPECT_EQ(again.derived.timestep, first.derived.timestep);
  EXPECT_EQ(again.derived.timestep_rule, first.derived.timestep_rule);
  EXPECT_EQ(again.derived.total_steps, first.derived.total_steps);
  EXPECT_EQ(again.derived.startup_steps, first.derived.startup_steps);
  EXPECT_EQ(again.derived.slabs, first.derived.slabs);
  EXPECT_EQ(again.spec.timestep, first.derived.timestep);
  // It is checked again: a resolved scene the core cannot run is refused, naming the field.
  v1::Scene broken = first.resolved;
  broken.mutable_run()->set_timestep(1.0);
  try {
    prepare_resolved(given, broken);
    FAIL() << "a timestep of 1 s ran";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("run.timestep"), std::string::npos) << e.what();
  }
}

// A run takes the derived values that preparation computed (Simulation(spec, derived)) instead of
// deriving again: they are the core's own for that spec.
TEST(SceneDefaults, PreparedDerivedValuesAreTheCoresOwn) {
  v1::Scene given = tiny_scene();
  apply_override(given, "texture.helix.wavelength=0.005");
  const PreparedScene prepared = prepare_scene(given);
  const dem::Derived core = dem::derive(prepared.spec);
  EXPECT_EQ(core.timestep, prepared.derived.timestep);
  EXPECT_EQ(core.timestep_rule, prepared.derived.timestep_rule);
  EXPECT_EQ(core.total_steps, prepared.derived.total_steps);
  EXPECT_EQ(core.particles, prepared.derived.particles);
  EXPECT_EQ(core.collision_time, prepared.derived.collision_time);
  EXPECT_EQ(core.particle_bead.rho_el, prepared.derived.particle_bead.rho_el);
  EXPECT_EQ(core.wall.beads.size(), prepared.derived.wall.beads.size());
  EXPECT_EQ(core.slabs, prepared.derived.slabs);
}

TEST(SceneDefaults, FillTheSelectedTextures) {
  v1::Scene given;
  given.mutable_texture()->mutable_random()->set_wavelength(0.023);
  given.mutable_run()->mutable_startup()->mutable_texture()->mutable_helix()->set_wavelength(0.025);
  const v1::Scene s = with_defaults(given);
  EXPECT_EQ(s.texture().random().beads_per_wavelength(), 44u);
  EXPECT_DOUBLE_EQ(s.texture().random().bead_diameter_ratio(), 0.1);
  EXPECT_EQ(s.run().startup().texture().helix().beads_per_wavelength(), 44u);
  EXPECT_TRUE(s.run().startup().texture().helix().has_start_angle());
}

TEST(SceneTranslation, CountFollowsTheFillFraction) {
  // N = 1250 Vf Df^2 for L = 1 m and d = 1.2 mm (docs/physics.md §1), to the nearest integer.
  EXPECT_EQ(particles_for_fill_fraction(0.15, 4 * 1.2e-3, 1.0, 1.2e-3), 3000u);
  EXPECT_EQ(particles_for_fill_fraction(0.15, 3.5 * 1.2e-3, 1.0, 1.2e-3), 2297u);   // 2296.875
  EXPECT_EQ(particles_for_fill_fraction(0.175, 2.5 * 1.2e-3, 1.0, 1.2e-3), 1367u);  // 1367.19
}

TEST(SceneTranslation, MapsEveryField) {
  const char* const every_field = R"(
    seed: 11
    particles { diameter: 0.001 density: 2000 count: 50 radial_speed: 0.1 }
    material { young_modulus: 2e8 poisson_ratio: 0.3 friction: 0.4 restitution: 0.7 restitution_speed: 2
               normal_damping: CONSTANT_RESTITUTION friction_cap: SPRING bead_damping: PARTICLE_VALUES
               normal_force_clip: false }
    pipe { diameter: 0.0035 length: 0.05 }
    texture { helix { wavelength: 0.025 beads_per_wavelength: 40 bead_diameter_ratio: 0.08 start_angle: 1 } }
    run { duration: 0.5 gravity: 5 neighbor_skin: 0.2 max_overlap: 0.5 }
    measure { sample_interval: 0.002 slabs: 10 snapshot_interval: 0.1 settle_time: 0.2
              jam { speed: 0.01 duration: 0.3 continue_after_jam: true } }
  )";
  const v1::Scene scene = parse_scene(every_field, "every field", false);
  const dem::SceneSpec spec = prepare_scene(scene).spec;
  EXPECT_EQ(spec.seed, 11u);
  EXPECT_DOUBLE_EQ(spec.particle_diameter, 0.001);
  EXPECT_DOUBLE_EQ(spec.material.density, 2000);
  EXPECT_DOUBLE_EQ(spec.material.young_modulus, 2e8);
  EXPECT_DOUBLE_EQ(spec.material.poisson_ratio, 0.3);
  EXPECT_DOUBLE_EQ(spec.material.friction, 0.4);
  EXPECT_DOUBLE_EQ(spec.material.restitution, 0.7);
  EXPECT_DOUBLE_EQ(spec.material.restitution_speed, 2);
  EXPECT_EQ(spec.material.normal_damping, dem::NormalDamping::constant_restitution);
  EXPECT_EQ(spec.material.friction_cap, dem::FrictionCap::spring);
  EXPECT_EQ(spec.material.bead_damping, dem::BeadDamping::particle_values);
  EXPECT_FALSE(spec.material.normal_force_clip);
  EXPECT_EQ(spec.count, 50u);
  EXPECT_DOUBLE_EQ(spec.radial_speed, 0.1);
  EXPECT_DOUBLE_EQ(spec.pipe_diameter, 0.0035);
  EXPECT_DOUBLE_EQ(spec.pipe_length, 0.05);
  EXPECT_EQ(spec.texture.kind, dem::TextureKind::helix);
  EXPECT_DOUBLE_EQ(spec.texture.wavelength, 0.025);
  EXPECT_EQ(spec.texture.beads_per_wavelength, 40);
  EXPECT_DOUBLE_EQ(spec.texture.bead_diameter_ratio, 0.08);
  EXPECT_DOUBLE_EQ(spec.texture.start_angle, 1);
  EXPECT_DOUBLE_EQ(spec.duration, 0.5);
  EXPECT_FALSE(spec.timestep.has_value());
  EXPECT_DOUBLE_EQ(spec.gravity, 5);
  EXPECT_DOUBLE_EQ(spec.neighbor_skin, 0.2);
  EXPECT_DOUBLE_EQ(spec.max_overlap, 0.5);
  EXPECT_DOUBLE_EQ(spec.sample_interval, 0.002);
  EXPECT_EQ(spec.slabs, 10);
  EXPECT_DOUBLE_EQ(spec.snapshot_interval, 0.1);
  EXPECT_DOUBLE_EQ(*spec.settle_time, 0.2);
  EXPECT_DOUBLE_EQ(spec.jam.speed, 0.01);
  EXPECT_DOUBLE_EQ(spec.jam.duration, 0.3);
  EXPECT_FALSE(spec.jam.stop_run);

  // A startup, for a smooth pipe ("{}" removes the texture).
  v1::Scene smooth = scene;
  apply_override(smooth, "texture={}");
  apply_override(smooth, "run.startup={duration: 0.1 texture {rings {wavelength: 0.01}}}");
  EXPECT_FALSE(smooth.has_texture());
  const dem::SceneSpec with_startup = prepare_scene(smooth).spec;
  EXPECT_EQ(with_startup.texture.kind, dem::TextureKind::none);
  EXPECT_DOUBLE_EQ(with_startup.startup_duration, 0.1);
  EXPECT_EQ(with_startup.startup_texture.kind, dem::TextureKind::rings);
  EXPECT_EQ(with_startup.startup_texture.beads_per_wavelength, 44);
}

TEST(SceneTranslation, ExplicitBodiesAndTheHelixOfThePaper) {
  const char* const with_bodies = R"(
    particles { bodies { position { x: 0.001 z: 0.2 } velocity { z: -1 } angular_velocity { y: 3 } } }
    pipe { diameter_ratio: 3.5 }
    texture { helix { wavelength: 0.025 } }
    run { duration: 0.01 }
  )";
  const PreparedScene p = prepare_scene(parse_scene(with_bodies, "bodies", false));
  ASSERT_EQ(p.spec.bodies.size(), 1u);
  EXPECT_EQ(p.spec.bodies[0].position, Eigen::Vector3d(0.001, 0, 0.2));
  EXPECT_EQ(p.spec.bodies[0].velocity, Eigen::Vector3d(0, 0, -1));
  EXPECT_EQ(p.spec.bodies[0].angular_velocity, Eigen::Vector3d(0, 3, 0));
  // docs/physics.md §8: Df 3.5, lambda 25 mm: 1760 beads and D' = 4.20517 mm.
  EXPECT_EQ(p.derived.wall.beads.size(), 1760u);
  EXPECT_NEAR(p.derived.wall.diameter, 4.20517e-3, 0.00001e-3);
}

TEST(SceneTranslation, TextAndJsonGiveTheSameScene) {
  const v1::Scene text =
      parse_scene("pipe { diameter_ratio: 3.5 } texture { line { wavelength: 0.023 } }", "t", false);
  const v1::Scene json = parse_scene(
      R"({"pipe": {"diameter_ratio": 3.5}, "texture": {"line": {"wavelength": 0.023}}})", "j", true);
  EXPECT_EQ(with_defaults(text).SerializeAsString(), with_defaults(json).SerializeAsString());
}

TEST(SceneValidation, CollectsEveryProblem) {
  v1::Scene scene = tiny_scene();
  apply_override(scene, "particles.diameter=-1");
  apply_override(scene, "material.poisson_ratio=0.7");
  apply_override(scene, "measure.jam.speed=0");
  try {
    prepare_scene(scene);
    FAIL() << "accepted";
  } catch (const SceneError& e) {
    std::vector<std::string> fields;
    for (const SceneProblem& p : e.problems()) fields.push_back(p.field);
    EXPECT_NE(std::find(fields.begin(), fields.end(), "particles.diameter"), fields.end());
    EXPECT_NE(std::find(fields.begin(), fields.end(), "material.poisson_ratio"), fields.end());
    EXPECT_NE(std::find(fields.begin(), fields.end(), "measure.jam.speed"), fields.end());
    EXPECT_NE(std::string(e.what()).find("material.poisson_ratio: is 0.7; must lie in (-1, 0.5)"),
              std::string::npos)
        << e.what();
  }
}

// One bad input: an edit of the tiny scene, the field the message must name and a part of the message.
struct BadInput {
  const char* name;
  std::function<void(v1::Scene&)> edit;
  const char* field;
  const char* says;
};

void PrintTo(const BadInput& c, std::ostream* out) { *out << c.name; }

std::function<void(v1::Scene&)> set(std::vector<std::string> assignments) {
  return [assignments](v1::Scene& s) {
    for (const std::string& a : assignments) apply_override(s, a);
  };
}

class RejectsBadInput : public ::testing::TestWithParam<BadInput> {};

TEST_P(RejectsBadInput, NamingTheField) {
  v1::Scene scene = tiny_scene();
  GetParam().edit(scene);
  try {
    prepare_scene(scene);
    FAIL() << "accepted";
  } catch (const SceneError& e) {
    bool named = false;
    for (const SceneProblem& p : e.problems())
      named = named || (p.field == GetParam().field && p.message.find(GetParam().says) != std::string::npos);
    EXPECT_TRUE(named) << "expected " << GetParam().field << ": ..." << GetParam().says << "...\ngot "
                       << e.what();
  }
}

v1::Body body_at(double x, double y, double z) {
  v1::Body b;
  b.mutable_position()->set_x(x);
  b.mutable_position()->set_y(y);
  b.mutable_position()->set_z(z);
  return b;
}

std::function<void(v1::Scene&)> bodies(std::vector<v1::Body> list) {
  return [list](v1::Scene& s) {
    s.mutable_particles()->clear_fill_fraction();
    for (const v1::Body& b : list) *s.mutable_particles()->add_bodies() = b;
  };
}

const BadInput kBadInputs[] = {
    {"negative_diameter", set({"particles.diameter=-0.001"}), "particles.diameter",
     "is -0.001 m; must be > 0"},
    {"zero_diameter", set({"particles.diameter=0"}), "particles.diameter", "must be > 0"},
    {"zero_density", set({"particles.density=0"}), "particles.density", "must be > 0"},
    {"nan_diameter", set({"particles.diameter=nan"}), "particles.diameter",
     "is nan; must be a finite number"},
    {"infinite_gravity", set({"run.gravity=inf"}), "run.gravity", "is inf; must be a finite number"},
    {"nan_body_velocity",
     [](v1::Scene& s) {
       bodies({body_at(0, 0, 0.005)})(s);
       apply_override(s, "particles.bodies[0].velocity.x=nan");
     },
     "particles.bodies[0].velocity.x", "must be a finite number"},
    {"zero_fill_fraction", set({"particles.fill_fraction=0"}), "particles.fill_fraction",
     "must lie in (0, 0.64]"},
    {"absurd_fill_fraction", set({"particles.fill_fraction=0.9"}), "particles.fill_fraction",
     "random close packing"},
    {"fill_fraction_of_no_particle", set({"particles.fill_fraction=1e-6"}), "particles.fill_fraction",
     "N = 0"},
    {"count_and_fill_fraction", set({"particles.count=10"}), "particles",
     "give exactly one of fill_fraction, count or bodies"},
    {"no_particles", [](v1::Scene& s) { s.mutable_particles()->clear_fill_fraction(); }, "particles",
     "gives no particles"},
    {"zero_count",
     [](v1::Scene& s) {
       s.mutable_particles()->clear_fill_fraction();
       s.mutable_particles()->set_count(0);
     },
     "particles.count", "is 0; must lie in [1, 1e+07]"},
    {"count_beyond_packing",
     [](v1::Scene& s) {
       s.mutable_particles()->clear_fill_fraction();
       s.mutable_particles()->set_count(1000);
     },
     "particles.count", "random close packing"},
    {"negative_radial_speed", set({"particles.radial_speed=-1"}), "particles.radial_speed", "must be >= 0"},
    {"negative_young_modulus", set({"material.young_modulus=-1e8"}), "material.young_modulus", "must be > 0"},
    {"poisson_ratio_half", set({"material.poisson_ratio=0.5"}), "material.poisson_ratio",
     "must lie in (-1, 0.5)"},
    {"poisson_ratio_minus_one", set({"material.poisson_ratio=-1"}), "material.poisson_ratio",
     "must lie in (-1, 0.5)"},
    {"zero_restitution", set({"material.restitution=0"}), "material.restitution", "must lie in (0, 1]"},
    {"restitution_above_one", set({"material.restitution=1.2"}), "material.restitution",
     "must lie in (0, 1]"},
    {"restitution_below_the_calibration", set({"material.restitution=0.005", "material.normal_force_clip=false"}),
     "material.restitution", "must be at least 0.01 with CONSTANT_RESTITUTION damping or normal_force_clip false"},
    {"constant_restitution_below_the_calibration",
     set({"material.restitution=0.005", "material.normal_damping=CONSTANT_RESTITUTION"}), "material.restitution",
     "must be at least 0.01"},
    {"zero_restitution_speed", set({"material.restitution_speed=0"}), "material.restitution_speed",
     "must be > 0"},
    {"unknown_enum_value", set({"material.friction_cap=7"}), "material.friction_cap",
     "is 7; must be one of FRICTION_CAP_UNSPECIFIED, TOTAL, SPRING"},
    {"negative_friction", set({"material.friction=-0.1"}), "material.friction", "must be >= 0"},
    {"pipe_not_wider_than_particle", set({"pipe.diameter_ratio=1"}), "pipe.diameter_ratio", "must be > 1"},
    {"pipe_diameter_below_particle",
     [](v1::Scene& s) {
       s.mutable_pipe()->clear_diameter_ratio();
       s.mutable_pipe()->set_diameter(0.001);
     },
     "pipe.diameter", "must be larger than a particle"},
    {"diameter_and_ratio", set({"pipe.diameter=0.005"}), "pipe", "gives both diameter and diameter_ratio"},
    {"negative_length", set({"pipe.length=-1"}), "pipe.length", "must be at least 4 particle diameters"},
    {"short_pipe", set({"pipe.length=0.004"}), "pipe.length",
     "must be at least 4 particle diameters = 0.0048 m"},
    {"beads_larger_than_pipe",
     set({"texture.helix.wavelength=0.005", "texture.helix.bead_diameter_ratio=1.5"}),
     "texture.helix.bead_diameter_ratio", "leave no room for a particle"},
    {"beads_leaving_no_room",
     set({"texture.helix.wavelength=0.005", "texture.helix.bead_diameter_ratio=0.8"}),
     "texture.helix.bead_diameter_ratio", "(0, 0.75)"},
    {"texture_without_wavelength", set({"texture.rings.beads_per_wavelength=10"}), "texture.rings.wavelength",
     "is not given; required"},
    {"negative_wavelength", set({"texture.line.wavelength=-0.02"}), "texture.line.wavelength", "must be > 0"},
    {"absurd_bead_count", set({"texture.helix.wavelength=1e-9"}), "texture.helix.wavelength",
     "beads; at most 1e+07"},
    {"no_bead_per_wavelength",
     set({"texture.helix.wavelength=0.005", "texture.helix.beads_per_wavelength=0"}),
     "texture.helix.beads_per_wavelength", "must be at least 1"},
    {"rings_longer_than_pipe", set({"texture.rings.wavelength=0.02"}), "texture.rings.wavelength",
     "gives no beads"},
    {"startup_bead_too_large",
     set({"run.startup.duration=0.001", "run.startup.texture.random.wavelength=0.005",
          "run.startup.texture.random.bead_diameter_ratio=2"}),
     "run.startup.texture.random.bead_diameter_ratio", "leave no room"},
    {"no_duration", [](v1::Scene& s) { s.mutable_run()->clear_duration(); }, "run.duration",
     "is not given; required"},
    {"zero_duration", set({"run.duration=0"}), "run.duration", "must be > 0"},
    {"negative_timestep", set({"run.timestep=-1e-7"}), "run.timestep", "must be > 0"},
    {"timestep_past_the_limit", set({"run.timestep=2e-6"}), "run.timestep", "must be at most 1.68"},
    {"timestep_fraction_past_the_limit", set({"run.timestep_fraction=0.05"}), "run.timestep_fraction",
     "must lie in (0, 1/30]"},
    {"timestep_and_its_fraction", set({"run.timestep=1e-7", "run.timestep_fraction=0.01"}), "run.timestep_fraction",
     "excludes run.timestep"},
    {"startup_texture_unlike_the_texture",
     set({"run.startup.duration=0.001", "run.startup.texture.helix.wavelength=0.005", "texture.helix.wavelength=0.0025"}),
     "run.startup.texture", "differs from texture"},
    {"startup_without_duration", set({"run.startup.texture.helix.wavelength=0.005"}), "run.startup.duration",
     "required when run.startup is given"},
    {"startup_longer_than_run", set({"run.startup.duration=0.01"}), "run.startup.duration",
     "must lie in (0, run.duration)"},
    {"zero_skin", set({"run.neighbor_skin=0"}), "run.neighbor_skin", "must lie in (0, 1]"},
    {"overlap_limit_above_one", set({"run.max_overlap=2"}), "run.max_overlap", "must lie in (0, 1]"},
    {"zero_sample_interval", set({"measure.sample_interval=0"}), "measure.sample_interval", "must be > 0"},
    {"sample_interval_below_a_step", set({"measure.sample_interval=1e-9"}), "measure.sample_interval",
     "must be at least one timestep"},
    {"too_many_default_slabs", set({"pipe.length=1e4", "particles.fill_fraction=1e-6"}), "measure.slabs",
     "give measure.slabs"},
    {"a_run_that_never_ends", set({"run.duration=1e300"}), "run.duration", "steps of"},
    {"a_default_timestep_too_small_to_end", set({"material.young_modulus=1e300"}), "run.duration",
     "at most 1e+12"},
    {"a_timestep_too_small_to_end", set({"run.timestep=1e-300"}), "run.timestep",
     "is 1e-300 s; gives 2e+297 steps in run.duration = 0.002 s; at most 1e+12 steps are allowed"},
    {"a_timestep_fraction_too_small_to_end", set({"run.timestep_fraction=1e-300"}), "run.timestep_fraction",
     "steps in run.duration = 0.002 s; at most 1e+12"},
    {"count_above_the_maximum",
     [](v1::Scene& s) {
       s.mutable_particles()->clear_fill_fraction();
       apply_override(s, "pipe.diameter_ratio=500");
       apply_override(s, "particles.count=20000000");
     },
     "particles.count", "is 2e+07; must lie in [1, 1e+07]"},
    {"restitution_below_the_pade_range", set({"material.restitution=1e-7"}), "material.restitution",
     "is 1e-07; must lie in (9.86456e-06, 1] with the VISCOELASTIC normal_damping"},
    {"diameter_far_below_si", set({"particles.diameter=1e-300"}), "particles.diameter", "sizes are in m"},
    {"zero_slabs", set({"measure.slabs=0"}), "measure.slabs", "must lie in [1, 1e+06]"},
    {"negative_snapshot_interval", set({"measure.snapshot_interval=-1"}), "measure.snapshot_interval",
     "must be >= 0"},
    {"settle_after_the_end", set({"measure.settle_time=0.002"}), "measure.settle_time",
     "must lie in [0, run.duration)"},
    {"zero_jam_speed", set({"measure.jam.speed=0"}), "measure.jam.speed", "must be > 0"},
    {"negative_jam_duration", set({"measure.jam.duration=-1"}), "measure.jam.duration", "must be > 0"},
    {"body_outside_the_pipe", bodies({body_at(0.003, 0, 0.005)}), "particles.bodies[0].position",
     "must lie inside the pipe"},
    {"body_below_the_pipe", bodies({body_at(0, 0, -0.001)}), "particles.bodies[0].position.z",
     "must lie in [0, pipe.length)"},
    {"overlapping_bodies", bodies({body_at(0, 0, 0.005), body_at(0.0005, 0, 0.005)}), "particles.bodies[0]",
     "overlaps particles.bodies[1] by 0.0007"},
    {"bodies_overlapping_across_the_seam", bodies({body_at(0, 0, 0.0001), body_at(0, 0, 0.0099)}),
     "particles.bodies[0]", "overlaps particles.bodies[1]"},
    {"body_in_a_bead",
     [](v1::Scene& s) {
       bodies({body_at(0.0022, 0, 0.0001)})(s);  // inside the pipe, but on the helix's first bead
       apply_override(s, "texture.helix.wavelength=0.005");
     },
     "particles.bodies[0]", "overlaps the bead at (0.0024"},
    {"many_overlapping_bodies", bodies(std::vector<v1::Body>(12, body_at(0, 0, 0.005))), "particles.bodies",
     "... and 56 more problems"},
};

INSTANTIATE_TEST_SUITE_P(Scene, RejectsBadInput, ::testing::ValuesIn(kBadInputs),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(SceneValidation, RefusesMoreBodiesThanThePipeHoldsWithoutComparingPairs) {
  // 100,000 bodies in one spot of a pipe that holds a few hundred: one problem, found at once.
  v1::Scene scene = tiny_scene();
  std::vector<v1::Body> many(100000, body_at(0, 0, 0.005));
  bodies(many)(scene);
  try {
    prepare_scene(scene);
    FAIL() << "accepted";
  } catch (const SceneError& e) {
    ASSERT_EQ(e.problems().size(), 1u) << e.what();
    EXPECT_EQ(e.problems()[0].field, "particles.bodies");
    EXPECT_NE(e.problems()[0].message.find("100000 bodies do not fit"), std::string::npos) << e.what();
  }
}

TEST(SceneValidation, AcceptsBodiesTouchingWithinTheOverlapLimit) {
  // A saved state has contacts that overlap a little; it must load again.
  v1::Scene scene = tiny_scene();
  bodies({body_at(0, 0, 0.005), body_at(0.00119, 0, 0.005), body_at(0.0018, 0, 0.002)})(scene);
  EXPECT_EQ(prepare_scene(scene).spec.bodies.size(), 3u);
}

TEST(SceneValidation, AcceptsTheTimestepAtItsLimit) {
  v1::Scene scene = tiny_scene();
  const double limit = prepare_scene(scene).derived.max_timestep;
  std::ostringstream timestep;
  timestep << std::setprecision(17) << limit * (1 - 1e-9);
  apply_override(scene, "run.timestep=" + timestep.str());
  EXPECT_LE(prepare_scene(scene).derived.timestep, limit);
}

}  // namespace
}  // namespace pipeflow::scene
