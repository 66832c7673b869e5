// Reading scenes (text format and JSON) and overriding fields with --set.
#include "scene/scene_file.h"

#include <gtest/gtest.h>
#include <google/protobuf/text_format.h>
#include <sys/stat.h>
#include <cmath>
#include <limits>
#include <random>

#include "common/text_file.h"

#include "support/test_support.h"

namespace pipeflow::scene {
namespace {

using testing::ScratchDir;

// The first problem's field and message, joined, for matching.
std::string problem_of(const SceneError& e) {
  return e.problems().front().field + ": " + e.problems().front().message;
}

template <class F>
std::string scene_error(F&& f) {
  try {
    f();
  } catch (const SceneError& e) {
    return problem_of(e);
  }
  ADD_FAILURE() << "no SceneError";
  return "";
}

TEST(SceneFile, ReadsTextFormatWithComments) {
  ScratchDir dir;
  const auto path = dir.write("a.scene", R"(# Df = 3.5
seed: 7  # any seed
particles { diameter: 0.0012 fill_fraction: 0.15 }
pipe { diameter_ratio: 3.5 length: 1 }
texture { helix { wavelength: 0.025 } }
material { friction_cap: SPRING }
)");
  const v1::Scene scene = read_scene_file(path);
  EXPECT_EQ(scene.seed(), 7u);
  EXPECT_DOUBLE_EQ(scene.particles().fill_fraction(), 0.15);
  EXPECT_DOUBLE_EQ(scene.pipe().diameter_ratio(), 3.5);
  EXPECT_DOUBLE_EQ(scene.texture().helix().wavelength(), 0.025);
  EXPECT_EQ(scene.material().friction_cap(), v1::SPRING);
  EXPECT_FALSE(scene.particles().has_count());
}

TEST(SceneFile, ReadsJsonByExtensionAndByFirstCharacter) {
  ScratchDir dir;
  const std::string json =
      R"({"seed": "5", "pipe": {"diameterRatio": 2.5}, "material": {"normal_damping": "CONSTANT_RESTITUTION"}})";
  for (const auto& path : {dir.write("a.json", json), dir.write("b.scene", "\n  " + json)}) {
    const v1::Scene scene = read_scene_file(path);
    EXPECT_EQ(scene.seed(), 5u) << path;
    EXPECT_DOUBLE_EQ(scene.pipe().diameter_ratio(), 2.5) << path;
    EXPECT_EQ(scene.material().normal_damping(), v1::CONSTANT_RESTITUTION) << path;
  }
}

TEST(SceneFile, UnknownTextFieldNamesTheLineAndField) {
  ScratchDir dir;
  const auto path = dir.write("a.scene", "seed: 1\nparticles {\n  diamter: 0.001\n}\n");
  const std::string problem = scene_error([&] { read_scene_file(path); });
  EXPECT_NE(problem.find("a.scene:3:"), std::string::npos) << problem;
  EXPECT_NE(problem.find("diamter"), std::string::npos) << problem;
}

TEST(SceneFile, MalformedTextNamesTheLine) {
  ScratchDir dir;
  const auto path = dir.write("a.scene", "seed: 1\n\npipe { length: }\n");
  const std::string problem = scene_error([&] { read_scene_file(path); });
  EXPECT_NE(problem.find("a.scene:3:16: Expected double"), std::string::npos) << problem;
}

// A value of the wrong type is named by its field, with its position and the type the field takes.
struct WrongValue {
  const char* text;
  const char* field;
  const char* says;
};

void PrintTo(const WrongValue& v, std::ostream* out) { *out << v.text; }

class WrongTextValue : public ::testing::TestWithParam<WrongValue> {};

TEST_P(WrongTextValue, IsNamedByItsField) {
  try {
    parse_scene(GetParam().text, "a.scene", false);
    FAIL() << "accepted";
  } catch (const SceneError& e) {
    ASSERT_EQ(e.problems().size(), 1u) << e.what();
    EXPECT_EQ(e.problems()[0].field, GetParam().field) << e.what();
    EXPECT_NE(e.problems()[0].message.find(GetParam().says), std::string::npos) << e.what();
  }
}

const WrongValue kWrongTextValues[] = {
    {"particles { count: -5 }", "particles.count", "a.scene:1:20: Expected integer, got: - (takes a uint32 value)"},
    {"particles {\n  count: 1.5\n}", "particles.count", "a.scene:2:10: Expected integer, got: 1.5"},
    {"particles { fill_fraction: \"abc\" }", "particles.fill_fraction", "Expected double, got: \"abc\""},
    {"seed: -1", "seed", "a.scene:1:7: Expected integer, got: -"},
    {"seed: 18446744073709551616", "seed", "Integer out of range"},
    {"material { normal_damping: SOFT }", "material.normal_damping",
     "(takes a NormalDamping (one of NORMAL_DAMPING_UNSPECIFIED, VISCOELASTIC, CONSTANT_RESTITUTION))"},
    // Repeated entries are counted, across the nesting and after a comment.
    {"particles { bodies { position { x: 0 } }\n# the second\nbodies { position { y: 0 x: one } } }",
     "particles.bodies[1].position.x", "a.scene:3:29: Expected double, got: one"},
    {"run { startup: { texture < helix { wavelength: \"0.025\" } > } }", "run.startup.texture.helix.wavelength",
     "Expected double"},
    // An unknown field is named in its message.
    {"pipe { length: 1 lenght: 2 }", "pipe.lenght", "has no field named \"lenght\""},
};

INSTANTIATE_TEST_SUITE_P(SceneFile, WrongTextValue, ::testing::ValuesIn(kWrongTextValues));

TEST(SceneFile, EverySyntaxErrorOfAFileIsListedWithItsLine) {
  ScratchDir dir;
  const auto path = dir.write("a.scene", R"(seed: 1
particles {
  diamter: 0.001
  fill_fraction: 0.15
}
pipe { length: one }
materal {
  friction_cap: SPRING
}
material {
  friction_cap: SPRNG
}
run { duration: 2 }
)");
  try {
    read_scene_file(path);
    FAIL() << "accepted";
  } catch (const SceneError& e) {
    ASSERT_EQ(e.problems().size(), 4u) << e.what();
    // An unknown field, a bad value, an unknown message (its block left out), an unknown enum value
    // (reported at the next line's token, the line before it left out).
    EXPECT_EQ(e.problems()[0].field, "particles.diamter") << e.what();
    EXPECT_NE(e.problems()[0].message.find("a.scene:3:"), std::string::npos) << e.what();
    EXPECT_EQ(e.problems()[1].field, "pipe.length") << e.what();
    EXPECT_NE(e.problems()[1].message.find("a.scene:6:16: Expected double, got: one"), std::string::npos) << e.what();
    EXPECT_NE(e.problems()[2].message.find("a.scene:7:"), std::string::npos) << e.what();
    EXPECT_NE(e.problems()[2].message.find("materal"), std::string::npos) << e.what();
    EXPECT_EQ(e.problems()[3].field, "material.friction_cap") << e.what();
    EXPECT_NE(e.problems()[3].message.find("SPRNG"), std::string::npos) << e.what();
  }
}

TEST(SceneFile, SyntaxErrorsAreListedUpToACap) {
  std::string text;
  for (int i = 0; i < 30; ++i) text += "seed: x" + std::to_string(i) + "\n";
  try {
    parse_scene(text, "a.scene", false);
    FAIL() << "accepted";
  } catch (const SceneError& e) {
    ASSERT_EQ(e.problems().size(), 21u) << e.what();
    EXPECT_NE(e.problems()[19].message.find("a.scene:20:7"), std::string::npos) << e.what();
    EXPECT_EQ(e.problems()[20].message, "more syntax errors after line 20, not listed: only the first 20 are");
  }
}

TEST(SceneFile, ASyntaxErrorAtNoFieldIsNamedByItsPosition) {
  const std::string problem = scene_error([] { parse_scene("seed: 1\n}", "a.scene", false); });
  EXPECT_EQ(problem.rfind("a.scene:2:1: ", 0), 0u) << problem;
  // At the first token the walk has no token before it (fuzz_scene found it reading an uninitialised
  // one: tests/fuzz/corpus/scene/crash-first-token.scene; deploy/test.sh --sanitize catches it here).
  const std::string first = scene_error([] { parse_scene(": 5", "a.scene", false); });
  EXPECT_EQ(first.rfind("a.scene:1:1: ", 0), 0u) << first;
}

TEST(SceneFile, WrongJsonValuesAreNamedByTheirField) {
  for (const auto& [json, field] : std::vector<std::pair<std::string, std::string>>{
           {R"({"particles": {"count": -5}})", "particles.count"},
           {R"({"particles": {"count": 1.5}})", "particles.count"},
           {R"({"particles": {"fill_fraction": "abc"}})", "particles.fill_fraction"},
           {R"({"seed": -1})", "seed"},
           {R"({"seed": 18446744073709551616})", "seed"}}) {
    const std::string problem = scene_error([&] { parse_scene(json, "x.json", true); });
    EXPECT_EQ(problem.rfind(field + ": x.json: not a valid JSON scene: ", 0), 0u) << problem;
  }
}

TEST(SceneFile, UnknownJsonFieldIsNamed) {
  const std::string problem = scene_error([] { parse_scene(R"({"pipe": {"lenght": 1}})", "x.json", true); });
  EXPECT_NE(problem.find("lenght"), std::string::npos) << problem;
}

TEST(SceneFile, MalformedJsonIsAnError) {
  const std::string problem = scene_error([] { parse_scene(R"({"pipe": {"length": 1})", "x.json", true); });
  EXPECT_NE(problem.find("x.json"), std::string::npos) << problem;
}

TEST(SceneFile, MissingFileOrADirectoryIsAnError) {
  const std::string missing = scene_error([] { read_scene_file("/nonexistent/scene"); });
  EXPECT_EQ(missing, "/nonexistent/scene: cannot read the scene file");
  ScratchDir dir;
  const std::string directory = scene_error([&] { read_scene_file(dir / ""); });
  EXPECT_NE(directory.find("is a directory"), std::string::npos) << directory;
}

TEST(SceneFile, AFifoOrADeviceIsRefusedWithoutReading) {
  ScratchDir dir;
  const std::filesystem::path fifo = dir / "scene.fifo";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  // Opening a FIFO with no writer would block: the test would hang rather than fail.
  const std::string from_fifo = scene_error([&] { read_scene_file(fifo); });
  EXPECT_NE(from_fifo.find("is a FIFO, not a regular file"), std::string::npos) << from_fifo;
  const std::string from_device = scene_error([] { read_scene_file("/dev/zero"); });
  EXPECT_EQ(from_device, "/dev/zero: is a character device, not a regular file (a scene file is read whole)");
  const std::string sweep = scene_error([] {
    v1::Scene message;
    read_message_file("/dev/zero", "sweep", message);
  });
  EXPECT_EQ(sweep, "/dev/zero: is a character device, not a regular file (a sweep file is read whole)");
}

TEST(SceneFile, AFileAboveTheSizeLimitIsRefused) {
  ScratchDir dir;
  const auto path = dir.write("huge.scene", "seed: 1\n");
  std::filesystem::resize_file(path, kMaxInputFileBytes + 1);  // sparse: takes no disk
  const std::string problem = scene_error([&] { read_scene_file(path); });
  EXPECT_NE(problem.find("is larger than 64 MiB"), std::string::npos) << problem;
}

TEST(SceneFile, PrintedSceneReadsBackEqual) {
  v1::Scene scene;
  scene.set_seed(9);
  auto* body = scene.mutable_particles()->add_bodies();
  body->mutable_position()->set_x(1e-3);
  body->mutable_velocity()->set_z(-0.1234567890123456789);
  scene.mutable_texture()->mutable_rings()->set_wavelength(0.023);
  const std::string text = print_scene(scene);
  const v1::Scene back = parse_scene(text, "printed", false);
  EXPECT_EQ(back.SerializeAsString(), scene.SerializeAsString()) << text;
  EXPECT_NE(text.find("bodies {"), std::string::npos);
}

// print_scene writes doubles by std::to_chars, not protobuf's printf: the text must stay protobuf's to
// the byte, since stored scenes are compared as text (a checkpoint's, the queue's).
TEST(SceneFile, PrintsDoublesAsProtobufDoes) {
  const double awkward[] = {0.1,     1.0 / 3,  -0.1234567890123456789, 1e8,     123456789012345678.0,
                            6e-07,   5e-324,   2.2250738585072014e-308, 1.7976931348623157e308,
                            -0.0,    0.0,      0.30000000000000004,     1e15,    1e16,  1e-5,  9.999999999999999e22,
                            0.023,   2.5,      std::numeric_limits<double>::infinity(),
                            std::numeric_limits<double>::quiet_NaN()};
  v1::Scene scene;
  std::mt19937_64 random(12);
  std::uniform_real_distribution<double> uniform(-1, 1);
  auto add_body = [&](double a, double b, double c) {
    auto* body = scene.mutable_particles()->add_bodies();
    body->mutable_position()->set_x(a);
    body->mutable_velocity()->set_y(b);
    body->mutable_angular_velocity()->set_z(c);
  };
  for (const double value : awkward) add_body(value, -value, value * 1e-3);
  for (int i = 0; i < 500; ++i) add_body(uniform(random), uniform(random) * 1e-9, std::ldexp(uniform(random), i - 250));
  scene.mutable_material()->set_young_modulus(1e8);
  scene.mutable_run()->set_timestep(6e-07);

  google::protobuf::TextFormat::Printer protobufs;
  protobufs.SetSingleLineMode(true);  // as print_scene prints each body
  std::string expected;
  for (const v1::Body& body : scene.particles().bodies()) {
    std::string line;
    protobufs.PrintToString(body, &line);
    expected += "  bodies {\n    " + line + "}\n";  // the line ends in a space
  }
  const std::string text = print_scene(scene);
  EXPECT_NE(text.find("particles {\n" + expected + "}\n"), std::string::npos) << text.substr(0, 2000);
  EXPECT_NE(text.find("young_modulus: 100000000\n"), std::string::npos) << text.substr(0, 2000);
  EXPECT_NE(text.find("timestep: 6e-07\n"), std::string::npos) << text.substr(0, 2000);
}

TEST(Override, SetsNumbersEnumsAndSeed) {
  v1::Scene scene;
  apply_override(scene, "pipe.diameter_ratio=4");
  apply_override(scene, "seed = 7");
  apply_override(scene, "material.friction_cap=SPRING");
  apply_override(scene, "particles.count=12");
  EXPECT_DOUBLE_EQ(scene.pipe().diameter_ratio(), 4);
  EXPECT_EQ(scene.seed(), 7u);
  EXPECT_EQ(scene.material().friction_cap(), v1::SPRING);
  EXPECT_EQ(scene.particles().count(), 12u);
}

TEST(Override, CreatesTheSubMessageAndSelectsTheTexture) {
  v1::Scene scene;
  scene.mutable_texture()->mutable_rings()->set_wavelength(0.023);
  apply_override(scene, "texture.helix.wavelength=0.025");
  EXPECT_EQ(scene.texture().kind_case(), v1::Texture::kHelix);
  EXPECT_DOUBLE_EQ(scene.texture().helix().wavelength(), 0.025);
  apply_override(scene, "run.startup.texture.helix.wavelength=0.025");
  EXPECT_TRUE(scene.run().has_startup());
  EXPECT_DOUBLE_EQ(scene.run().startup().texture().helix().wavelength(), 0.025);
}

TEST(Override, SetsAMessageFromTextFormat) {
  v1::Scene scene;
  apply_override(scene, "run.startup={duration: 0.3 texture {helix {wavelength: 0.025}}}");
  EXPECT_DOUBLE_EQ(scene.run().startup().duration(), 0.3);
  EXPECT_DOUBLE_EQ(scene.run().startup().texture().helix().wavelength(), 0.025);
  apply_override(scene, "run.startup={}");  // removes it: an empty startup would still count as given
  EXPECT_FALSE(scene.run().has_startup());
}

TEST(Override, IndexesAndAppendsBodies) {
  v1::Scene scene;
  apply_override(scene, "particles.bodies[0].velocity.z=-2");
  apply_override(scene, "particles.bodies[1].position.x=0.001");
  apply_override(scene, "particles.bodies[0].position.z=0.5");
  ASSERT_EQ(scene.particles().bodies_size(), 2);
  EXPECT_DOUBLE_EQ(scene.particles().bodies(0).velocity().z(), -2);
  EXPECT_DOUBLE_EQ(scene.particles().bodies(0).position().z(), 0.5);
  EXPECT_DOUBLE_EQ(scene.particles().bodies(1).position().x(), 0.001);
  const std::string problem = scene_error([&] { apply_override(scene, "particles.bodies[5].position.x=0"); });
  EXPECT_NE(problem.find("at most 2"), std::string::npos) << problem;
}

// A scene with a 2 s run, a 0.3 s startup and statistics from 0.7 s.
v1::Scene phased_scene() {
  return parse_scene("run { duration: 2 startup { duration: 0.3 } }\nmeasure { settle_time: 0.7 }", "a.scene", false);
}

TEST(Override, ShorteningTheRunScalesThePhasesThatNoLongerFit) {
  v1::Scene scene = phased_scene();
  const std::vector<std::string> notes = apply_overrides(scene, {"run.duration=0.2"});
  EXPECT_DOUBLE_EQ(scene.run().duration(), 0.2);
  EXPECT_DOUBLE_EQ(scene.run().startup().duration(), 0.03);  // its share of the run, 15 %
  EXPECT_DOUBLE_EQ(scene.measure().settle_time(), 0.07);      // 35 %
  ASSERT_EQ(notes.size(), 2u);
  EXPECT_EQ(notes[0],
            "run.startup.duration = 0.3 s does not fit in run.duration = 0.2 s: scaled with it to 0.03 s "
            "(--set run.startup.duration=... to choose)");
  EXPECT_NE(notes[1].find("measure.settle_time = 0.7 s"), std::string::npos) << notes[1];
  // What is scaled is in the scene: printed and read back, it is the scene that runs.
  EXPECT_EQ(print_scene(parse_scene(print_scene(scene), "b.scene", false)), print_scene(scene));
}

TEST(Override, ShorteningLeavesWhatFitsAndWhatIsSetAlone) {
  v1::Scene fits = phased_scene();
  EXPECT_TRUE(apply_overrides(fits, {"run.duration=1"}).empty());
  EXPECT_DOUBLE_EQ(fits.run().startup().duration(), 0.3);
  EXPECT_DOUBLE_EQ(fits.measure().settle_time(), 0.7);

  v1::Scene settle_given = phased_scene();
  const auto notes = apply_overrides(settle_given, {"measure.settle_time=0.1", "run.duration=0.2"});
  EXPECT_DOUBLE_EQ(settle_given.measure().settle_time(), 0.1);
  EXPECT_DOUBLE_EQ(settle_given.run().startup().duration(), 0.03);
  EXPECT_EQ(notes.size(), 1u);

  // A whole run.startup given, too small a settle time set explicitly: left for validation to refuse.
  v1::Scene startup_given = phased_scene();
  apply_overrides(startup_given, {"run.duration=0.2", "run.startup={duration: 0.5}", "measure.settle_time=0.4"});
  EXPECT_DOUBLE_EQ(startup_given.run().startup().duration(), 0.5);
  EXPECT_DOUBLE_EQ(startup_given.measure().settle_time(), 0.4);

  // Without the phases in the scene, nothing is added.
  v1::Scene bare = parse_scene("run { duration: 2 }", "a.scene", false);
  EXPECT_TRUE(apply_overrides(bare, {"run.duration=0.2"}).empty());
  EXPECT_FALSE(bare.run().has_startup());
  EXPECT_FALSE(bare.has_measure());
}

TEST(Override, UnknownPathIsNamed) {
  v1::Scene scene;
  const std::string problem = scene_error([&] { apply_override(scene, "pipe.lenght=1"); });
  EXPECT_EQ(problem.rfind("pipe.lenght: unknown field \"lenght\"", 0), 0u) << problem;
  EXPECT_NE(problem.find("length"), std::string::npos) << problem;  // lists the fields there are
}

TEST(Override, BadValuesAreNamed) {
  v1::Scene scene;
  struct Case {
    const char* assignment;
    const char* expected;
  };
  for (const Case& c :
       {Case{"pipe.length=abc", "pipe.length: \"abc\" is not a valid double"},
        Case{"material.friction_cap=SOMETIMES", "one of FRICTION_CAP_UNSPECIFIED, TOTAL, SPRING"},
        Case{"particles.count=-3", "particles.count: \"-3\" is not a valid uint32"},
        Case{"pipe.length.x=1", "length is a double, not a message"},
        Case{"particles.bodies=1", "particles.bodies: bodies is a list"},
        Case{"seed", "an override is written path=value"}}) {
    const std::string problem = scene_error([&] { apply_override(scene, c.assignment); });
    EXPECT_NE(problem.find(c.expected), std::string::npos) << c.assignment << " -> " << problem;
  }
}

}  // namespace
}  // namespace pipeflow::scene
