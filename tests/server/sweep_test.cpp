// Sweeps: reading, expansion into points, every refusal, validation of each point, and the canonical
// scene hash. Validation only: nothing here runs a simulation.
#include "sweep.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <set>
#include <string>

#include "scene/scene_file.h"
#include "scene/scene_preparation.h"

namespace pipeflow::server {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

// About 30 particles in a 10 mm pipe: valid, and quick to validate.
const std::string kBase = R"(base {
  seed: 3
  particles { fill_fraction: 0.15 }
  pipe { diameter_ratio: 4 length: 0.01 }
  run { duration: 0.002 }
  measure { sample_interval: 0.0002 }
}
)";

v1::Sweep sweep_of(const std::string& axes) { return parse_sweep(kBase + axes, "test.sweep", false); }

// The problems of a refused sweep, each as "field: message".
std::vector<std::string> problems_of(const v1::Sweep& sweep,
                                     std::size_t max_points = kDefaultMaxSweepPoints) {
  try {
    expand_sweep(sweep, max_points);
  } catch (const SweepError& e) {
    std::vector<std::string> lines;
    for (const auto& p : e.problems()) lines.push_back(p.field + ": " + p.message);
    return lines;
  }
  ADD_FAILURE() << "the sweep was accepted";
  return {};
}

std::string values_of(const SweepPoint& point) {
  std::string text;
  for (const v1::AxisValue& value : point.values) text += value.path() + "=" + value.value() + " ";
  return text;
}

v1::Scene resolved(const std::string& scene_text, bool json = false) {
  return scene::prepare_scene(scene::parse_scene(scene_text, "test.scene", json)).resolved;
}

// The resolved scene of `scene_text` with one --set override.
v1::Scene resolved_with(const std::string& scene_text, const std::string& assignment) {
  v1::Scene scene = scene::parse_scene(scene_text, "test.scene", false);
  scene::apply_override(scene, assignment);
  return scene::prepare_scene(scene).resolved;
}

TEST(SweepExpansion, CartesianProductWithTheFirstAxisSlowest) {
  const auto points = expand_sweep(sweep_of(R"(
    axes { path: "pipe.diameter_ratio" values: [3.5, 4.0, 5.0] }
    axes { path: "seed" values: [1, 2] })"));
  ASSERT_EQ(points.size(), 6u);
  std::vector<std::string> order;
  for (const SweepPoint& point : points) order.push_back(values_of(point));
  EXPECT_THAT(order, ElementsAre("pipe.diameter_ratio=3.5 seed=1 ", "pipe.diameter_ratio=3.5 seed=2 ",
                                 "pipe.diameter_ratio=4 seed=1 ", "pipe.diameter_ratio=4 seed=2 ",
                                 "pipe.diameter_ratio=5 seed=1 ", "pipe.diameter_ratio=5 seed=2 "));
  for (std::size_t i = 0; i < points.size(); ++i) EXPECT_EQ(points[i].index, i);
  EXPECT_DOUBLE_EQ(points[4].scene.pipe().diameter_ratio(), 5.0);
  EXPECT_EQ(points[4].scene.seed(), 1u);
  EXPECT_EQ(points[3].scene.seed(), 2u);
  // The rest of the base is kept, and the resolved scene has the defaults.
  EXPECT_DOUBLE_EQ(points[3].scene.pipe().length(), 0.01);
  EXPECT_FALSE(points[3].scene.particles().has_diameter());
  EXPECT_DOUBLE_EQ(points[3].resolved.particles().diameter(), 1.2e-3);
  EXPECT_TRUE(points[3].resolved.run().has_timestep());
}

TEST(SweepExpansion, ThreeAxesMultiply) {
  const auto points = expand_sweep(sweep_of(R"(
    axes { path: "pipe.diameter_ratio" values: [3.5, 4] }
    axes { path: "particles.fill_fraction" values: [0.1, 0.15, 0.2] }
    axes { path: "seed" range { first: 1 count: 4 } })"));
  ASSERT_EQ(points.size(), 24u);
  EXPECT_EQ(values_of(points[0]), "pipe.diameter_ratio=3.5 particles.fill_fraction=0.1 seed=1 ");
  EXPECT_EQ(values_of(points[5]), "pipe.diameter_ratio=3.5 particles.fill_fraction=0.15 seed=2 ");
  EXPECT_EQ(values_of(points[23]), "pipe.diameter_ratio=4 particles.fill_fraction=0.2 seed=4 ");
}

TEST(SweepExpansion, SeedRangeCountsFromFirst) {
  const auto points = expand_sweep(sweep_of(R"(axes { path: "seed" range { first: 7 count: 3 } })"));
  ASSERT_EQ(points.size(), 3u);
  EXPECT_EQ(points[0].scene.seed(), 7u);
  EXPECT_EQ(points[1].scene.seed(), 8u);
  EXPECT_EQ(points[2].scene.seed(), 9u);
  EXPECT_EQ(points[2].values[0].value(), "9");
}

TEST(SweepExpansion, SeedRangeReachesTheLargestSeed) {
  const auto points =
      expand_sweep(sweep_of(R"(axes { path: "seed" range { first: 18446744073709551614 count: 2 } })"));
  ASSERT_EQ(points.size(), 2u);
  EXPECT_EQ(points[1].scene.seed(), 18446744073709551615u);
}

TEST(SweepExpansion, TextValuesSetEnumsAndMessages) {
  const auto points = expand_sweep(sweep_of(R"(
    axes { path: "material.friction_cap" text_values: ["TOTAL", "SPRING"] }
    axes { path: "texture" text_values: ["{}", "{helix {wavelength: 0.005}}"] })"));
  ASSERT_EQ(points.size(), 4u);
  EXPECT_EQ(points[0].scene.material().friction_cap(), v1::TOTAL);
  EXPECT_EQ(points[2].scene.material().friction_cap(), v1::SPRING);
  EXPECT_FALSE(points[2].scene.texture().has_helix());
  EXPECT_DOUBLE_EQ(points[3].scene.texture().helix().wavelength(), 0.005);
}

TEST(SweepExpansion, LinkedAxesTakeTheValueOfTheSameIndex) {
  const auto points = expand_sweep(sweep_of(R"(
    axes {
      path: "texture"
      text_values: ["{}", "{helix {wavelength: 0.005}}", "{helix {wavelength: 0.0025}}"]
      linked { path: "run.startup" text_values: ["{duration: 0.001 texture {helix {wavelength: 0.005}}}", "{}", "{}"] }
      linked { path: "measure.settle_time" values: [0.0015, 0.001, 0.001] }
    }
    axes { path: "seed" range { first: 1 count: 2 } })"));
  ASSERT_EQ(points.size(), 6u);
  for (const SweepPoint& point : points) {
    const bool smooth = point.index < 2;
    EXPECT_EQ(point.resolved.run().has_startup(), smooth) << point.index;
    EXPECT_DOUBLE_EQ(point.resolved.measure().settle_time(), smooth ? 0.0015 : 0.001);
    EXPECT_EQ(point.values.size(), 2u);  // the axes' values, not the linked ones
  }
  EXPECT_DOUBLE_EQ(points[4].resolved.texture().helix().wavelength(), 0.0025);
  EXPECT_EQ(values_of(points[4]), "texture={helix {wavelength: 0.0025}} seed=1 ");
}

TEST(SweepRefusal, LinkedAxesWithAnotherCountOrAFieldSetTwice) {
  EXPECT_THAT(problems_of(sweep_of(R"(
    axes { path: "pipe.diameter_ratio" values: [3, 4] linked { path: "measure.settle_time" values: [0.001] } })")),
              ElementsAre("axes[0].linked[0]: 1 values: give one per value of axes[0], 2"));
  EXPECT_THAT(problems_of(sweep_of(R"(
    axes { path: "seed" values: [1, 2] }
    axes { path: "pipe.diameter_ratio" values: [3, 4] linked { path: "seed" values: [5, 6] } })")),
              ElementsAre(HasSubstr("axes[1].linked[0].path: \"seed\" and \"seed\" of an earlier axis")));
}

TEST(SweepExpansion, NoAxesIsTheBaseAlone) {
  const v1::Sweep sweep = sweep_of("");
  const auto points = expand_sweep(sweep);
  ASSERT_EQ(points.size(), 1u);
  EXPECT_TRUE(points[0].values.empty());
  EXPECT_EQ(points[0].scene.SerializeAsString(), sweep.base().SerializeAsString());
}

TEST(SweepRefusal, EmptyAxis) {
  EXPECT_THAT(problems_of(sweep_of(R"(axes { path: "seed" })")),
              ElementsAre("axes[0]: no values: give values, text_values or range"));
  EXPECT_THAT(problems_of(sweep_of(R"(axes { path: "seed" range { first: 1 count: 0 } })")),
              ElementsAre("axes[0].range.count: 0: a range needs at least one value"));
}

TEST(SweepRefusal, TwoKindsOfValuesOnOneAxis) {
  EXPECT_THAT(problems_of(sweep_of(R"(axes { path: "seed" values: [1] range { first: 2 count: 2 } })")),
              ElementsAre("axes[0]: give only one of values, text_values and range"));
}

TEST(SweepRefusal, EmptyPath) {
  EXPECT_THAT(problems_of(sweep_of(R"(axes { path: " " values: [1] })")),
              ElementsAre(HasSubstr("axes[0].path: empty")));
}

TEST(SweepRefusal, UnknownPathIsNamedOnce) {
  const auto problems = problems_of(sweep_of(R"(
    axes { path: "seed" values: [1, 2] }
    axes { path: "pipe.diameter_rato" values: [3.5, 4, 5] })"));
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_THAT(problems[0], HasSubstr("axes[1]: pipe.diameter_rato: unknown field \"diameter_rato\" in Pipe"));
}

TEST(SweepRefusal, EveryValueTheFieldDoesNotTake) {
  const auto problems = problems_of(sweep_of(R"(axes { path: "seed" values: [1, 2.5, 3, 4.5] })"));
  ASSERT_EQ(problems.size(), 2u);
  EXPECT_THAT(problems[0], HasSubstr("axes[0]: seed: \"2.5\" is not a valid"));
  EXPECT_THAT(problems[1], HasSubstr("axes[0]: seed: \"4.5\" is not a valid"));
  EXPECT_THAT(problems_of(sweep_of(R"(axes { path: "material.friction_cap" text_values: ["CAPPED"] })")),
              ElementsAre(HasSubstr("axes[0]: material.friction_cap: \"CAPPED\" is not a valid")));
}

TEST(SweepRefusal, DuplicateAxes) {
  EXPECT_THAT(
      problems_of(sweep_of(R"(
    axes { path: "seed" values: [1, 2] }
    axes { path: "seed" values: [3] })")),
      ElementsAre(HasSubstr("axes[1].path: \"seed\" and \"seed\" of an earlier axis set the same field")));
  // One path inside another: the order of the axes would decide which value wins.
  EXPECT_THAT(problems_of(sweep_of(R"(
    axes { path: "run.startup.duration" values: [0.001] }
    axes { path: "run.startup" text_values: ["{duration: 0.0005}"] })")),
              ElementsAre(HasSubstr("axes[1].path: \"run.startup\" and \"run.startup.duration\"")));
}

TEST(SweepRefusal, RepeatedValue) {
  EXPECT_THAT(problems_of(sweep_of(R"(axes { path: "pipe.diameter_ratio" values: [4, 4.0] })")),
              ElementsAre("axes[0]: the value 4 appears twice: each point would run twice"));
}

TEST(SweepRefusal, TooManyPoints) {
  const v1::Sweep sweep = sweep_of(R"(
    axes { path: "pipe.diameter_ratio" values: [3.5, 4] }
    axes { path: "seed" range { first: 1 count: 3 } })");
  EXPECT_EQ(expand_sweep(sweep, 6).size(), 6u);
  EXPECT_THROW(expand_sweep(sweep, 5), SweepTooLargeError);
  EXPECT_THAT(problems_of(sweep, 5), ElementsAre("axes: 6 points: at most 5 in one sweep"));
}

TEST(SweepRefusal, TooManyPointsByDefaultWithoutExpanding) {
  // 1000 x 1000 x 1000 points: refused from the counts alone.
  const v1::Sweep sweep = sweep_of(R"(
    axes { path: "seed" range { first: 1 count: 1000 } }
    axes { path: "particles.count" range { first: 1 count: 1000 } }
    axes { path: "measure.slabs" range { first: 1 count: 1000 } })");
  EXPECT_THAT(problems_of(sweep), ElementsAre("axes: 1000000000 points: at most 100000 in one sweep"));
  EXPECT_THAT(problems_of(sweep_of(R"(axes { path: "seed" range { first: 1 count: 1000000000000 } })")),
              ElementsAre("axes[0].range.count: 1000000000000 values: at most 100000 points in one sweep"));
  EXPECT_THAT(
      problems_of(sweep_of(R"(axes { path: "seed" range { first: 18446744073709551615 count: 2 } })")),
      ElementsAre("axes[0].range: 2 values from 18446744073709551615 pass 2^64 - 1"));
}

TEST(SweepRefusal, EveryAxisProblemAtOnce) {
  const auto problems = problems_of(sweep_of(R"(
    axes { path: "seed" }
    axes { path: "pipe.nope" values: [1] }
    axes { path: "pipe.length" values: [0.01, 0.01] })"));
  EXPECT_EQ(problems.size(), 3u);
}

TEST(SweepValidation, ErrorsNameThePointAndItsValues) {
  const auto problems = problems_of(sweep_of(R"(
    axes { path: "particles.fill_fraction" values: [0.15, 0.9] }
    axes { path: "seed" values: [1, 2] })"));
  // Points 2 and 3 fill beyond random close packing; both are reported, with the field and the value.
  ASSERT_EQ(problems.size(), 2u);
  EXPECT_THAT(problems[0],
              HasSubstr("point 2 (particles.fill_fraction=0.9, seed=1): particles.fill_fraction: "));
  EXPECT_THAT(problems[0], HasSubstr("0.9"));
  EXPECT_THAT(problems[1],
              HasSubstr("point 3 (particles.fill_fraction=0.9, seed=2): particles.fill_fraction: "));
}

TEST(SweepValidation, ProblemsOfTheBaseAreReportedForEveryPoint) {
  const v1::Sweep sweep = parse_sweep(R"(base { particles { count: 5 } }
    axes { path: "seed" values: [1, 2] })",
                                      "test.sweep", false);
  const auto problems = problems_of(sweep);
  ASSERT_EQ(problems.size(), 2u);
  EXPECT_THAT(problems[0], HasSubstr("point 0 (seed=1): run.duration: "));
  EXPECT_THAT(problems[1], HasSubstr("point 1 (seed=2): run.duration: "));
}

TEST(SweepValidation, MessageListsEveryProblem) {
  try {
    expand_sweep(sweep_of(R"(axes { path: "pipe.diameter_ratio" values: [0.5, 4, 0.8] })"));
    FAIL() << "accepted";
  } catch (const SweepError& e) {
    // Point 0 is too narrow for any particle, which makes its fill fraction give none as well.
    EXPECT_THAT(e.what(), HasSubstr("bad sweep (3 problems):"));
    EXPECT_THAT(e.what(), HasSubstr("\n  point 0 (pipe.diameter_ratio=0.5): particles.fill_fraction: "));
    EXPECT_THAT(e.what(), HasSubstr("\n  point 0 (pipe.diameter_ratio=0.5): pipe.diameter_ratio: "));
    EXPECT_THAT(e.what(), HasSubstr("\n  point 2 (pipe.diameter_ratio=0.8): pipe.diameter_ratio: "));
  }
}

TEST(SweepFile, TextAndJsonReadAlike) {
  const v1::Sweep text = sweep_of(R"(axes { path: "seed" values: [1, 2] })");
  const v1::Sweep json = parse_sweep(R"({"base": {"seed": 3, "particles": {"fillFraction": 0.15},
    "pipe": {"diameterRatio": 4, "length": 0.01}, "run": {"duration": 0.002},
    "measure": {"sampleInterval": 0.0002}}, "axes": [{"path": "seed", "values": [1, 2]}]})",
                                     "test.json", true);
  EXPECT_EQ(text.SerializeAsString(), json.SerializeAsString());
}

TEST(SweepFile, SyntaxErrorsNameTheFieldAndTheLine) {
  try {
    parse_sweep("base { seed: 1 }\naxes { path: \"seed\" valuse: [1] }\n", "bad.sweep", false);
    FAIL() << "accepted";
  } catch (const SweepError& e) {
    ASSERT_FALSE(e.problems().empty());
    EXPECT_EQ(e.problems()[0].field, "axes[0].valuse");
    EXPECT_THAT(e.problems()[0].message, HasSubstr("bad.sweep:2:"));
    EXPECT_THAT(e.problems()[0].message, HasSubstr("valuse"));
  }
  EXPECT_THROW(parse_sweep(R"({"axes": [{"paths": "seed"}]})", "bad.json", true), SweepError);
  EXPECT_THROW(read_sweep_file("/nonexistent/sweep"), SweepError);
}

TEST(SweepFile, ExampleExpandsAndValidates) {
  const auto path = std::filesystem::path(PIPEFLOW_EXAMPLES_DIR) / "sweeps" / "df-seeds-short.sweep";
  const auto points = expand_sweep(read_sweep_file(path));
  ASSERT_EQ(points.size(), 9u);
  EXPECT_EQ(values_of(points[0]), "pipe.diameter_ratio=3.5 seed=1 ");
  EXPECT_EQ(values_of(points[8]), "pipe.diameter_ratio=4.5 seed=3 ");
  for (const SweepPoint& point : points) {
    EXPECT_DOUBLE_EQ(point.resolved.pipe().length(), 0.1);  // short pipes
    EXPECT_TRUE(point.resolved.run().has_timestep());
  }
}

TEST(AxisValue, ShortestExactForm) {
  EXPECT_EQ(format_axis_value(4.0), "4");
  EXPECT_EQ(format_axis_value(3.5), "3.5");
  EXPECT_EQ(format_axis_value(0.025), "0.025");
  EXPECT_EQ(format_axis_value(1e-5), "1e-05");
  EXPECT_EQ(format_axis_value(0.1 + 0.2), "0.30000000000000004");  // exact, so it round-trips
}

TEST(SceneHash, Fnv1aReferenceValues) {
  // The published FNV-1a 64 test vectors.
  EXPECT_EQ(fnv1a64(""), 0xcbf29ce484222325ull);
  EXPECT_EQ(fnv1a64("a"), 0xaf63dc4c8601ec8cull);
  EXPECT_EQ(fnv1a64("foobar"), 0x85944171f73967e8ull);
  EXPECT_EQ(fnv1a64("bar", fnv1a64("foo")), fnv1a64("foobar"));
}

const std::string kScene = R"(
  seed: 3
  particles { fill_fraction: 0.15 }
  pipe { diameter_ratio: 4 length: 0.01 }
  run { duration: 0.002 }
  measure { sample_interval: 0.0002 })";

// The scene of kScene written another way: fields in another order.
const std::string kReordered = R"(
  measure { sample_interval: 0.0002 }
  run { duration: 0.002 }
  pipe { length: 0.01 diameter_ratio: 4 }
  particles { fill_fraction: 0.15 }
  seed: 3)";

// ... with every default written out, an empty texture for the smooth wall, decimals written otherwise.
const std::string kDefaultsWritten = R"(
  seed: 3
  particles { fill_fraction: 1.5e-1 diameter: 0.0012 density: 2650 radial_speed: 0.01 }
  material { young_modulus: 1e8 poisson_ratio: 0.24 friction: 0.5 restitution: 0.5
             normal_damping: VISCOELASTIC friction_cap: TOTAL bead_damping: SAME_RESTITUTION
             normal_force_clip: true }
  pipe { diameter_ratio: 4.0 length: 0.010 }
  texture { }
  run { duration: 2e-3 gravity: 9.81 neighbor_skin: 0.3 max_overlap: 0.75 }
  measure { sample_interval: 0.0002 snapshot_interval: 0
            jam { speed: 1e-3 duration: 0.5 continue_after_jam: false } })";

// ... in JSON.
const std::string kJson = R"({"seed": "3", "particles": {"fillFraction": 0.15},
  "pipe": {"diameterRatio": 4.0, "length": 1e-2}, "run": {"duration": 0.002},
  "measure": {"sampleInterval": 2e-4}})";

TEST(SceneHash, SameSceneWrittenDifferently) {
  const std::uint64_t hash = canonical_scene_hash(resolved(kScene), "0.1.0");
  EXPECT_EQ(hash, canonical_scene_hash(resolved(kScene), "0.1.0"));
  EXPECT_EQ(hash, canonical_scene_hash(resolved(kReordered), "0.1.0"));
  EXPECT_EQ(hash, canonical_scene_hash(resolved(kDefaultsWritten), "0.1.0"));
  EXPECT_EQ(hash, canonical_scene_hash(resolved(kJson, true), "0.1.0"));
}

TEST(SceneHash, DefaultsThatFollowFromOtherFields) {
  // The default timestep, written out exactly, is the same scene.
  const v1::Scene defaulted = resolved(kScene);
  const std::string timestep = format_axis_value(defaulted.run().timestep());
  EXPECT_EQ(canonical_scene_hash(defaulted, "0.1.0"),
            canonical_scene_hash(resolved_with(kScene, "run.timestep=" + timestep), "0.1.0"));
}

TEST(SceneHash, DifferentScenesOrVersionsDiffer) {
  const std::uint64_t hash = canonical_scene_hash(resolved(kScene), "0.1.0");
  EXPECT_NE(hash, canonical_scene_hash(resolved(kScene), "0.1.1"));
  EXPECT_NE(hash, canonical_scene_hash(resolved(kScene), ""));
  EXPECT_NE(hash, canonical_scene_hash(resolved_with(kScene, "seed=4"), "0.1.0"));
  EXPECT_NE(hash, canonical_scene_hash(resolved_with(kScene, "pipe.diameter_ratio=4.5"), "0.1.0"));
  EXPECT_NE(hash, canonical_scene_hash(resolved_with(kScene, "material.friction_cap=SPRING"), "0.1.0"));
  EXPECT_NE(hash, canonical_scene_hash(resolved_with(kScene, "material.restitution=0.6"), "0.1.0"));
  EXPECT_NE(hash, canonical_scene_hash(resolved_with(kScene, "material.restitution_speed=2"), "0.1.0"));
  EXPECT_NE(hash, canonical_scene_hash(resolved_with(kScene, "material.normal_force_clip=false"), "0.1.0"));
  EXPECT_NE(hash,
            canonical_scene_hash(resolved_with(kScene, "measure.jam.continue_after_jam=true"), "0.1.0"));
  EXPECT_NE(hash, canonical_scene_hash(resolved_with(kScene, "texture.helix.wavelength=0.005"), "0.1.0"));
}

TEST(SceneHash, SweepPointsHashApart) {
  const auto points = expand_sweep(sweep_of(R"(
    axes { path: "pipe.diameter_ratio" values: [3.5, 4] }
    axes { path: "seed" values: [1, 2] })"));
  std::set<std::uint64_t> hashes;
  for (const SweepPoint& point : points) hashes.insert(canonical_scene_hash(point.resolved, "0.1.0"));
  EXPECT_EQ(hashes.size(), points.size());
  // Point 3 (diameter ratio 4, seed 2) is the scene the base gives with those two values set.
  EXPECT_EQ(canonical_scene_hash(points[3].resolved, "0.1.0"),
            canonical_scene_hash(resolved_with(kScene, "seed=2"), "0.1.0"));
}

}  // namespace
}  // namespace pipeflow::server
