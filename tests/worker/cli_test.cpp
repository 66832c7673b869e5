// The real pipeflow-worker binary: exit codes (0 done, 2 usage or a bad scene, 3 unstable), messages
// that name the field, the JSON summary, --save-scene, the XDMF beside the run file, and a run stopped
// by a signal and resumed.
#include <google/protobuf/struct.pb.h>
#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <numeric>

#include "pipeflow/v1/service.pb.h"
#include "runfile/h5md_format.h"
#include "runfile/run_file.h"
#include "scene/scene_file.h"
#include "support/h5_datasets.h"
#include "support/test_support.h"

namespace pipeflow::worker {
namespace {

using testing::expect_same_datasets;
using testing::ScratchDir;

struct Outcome {
  int exit_code = -1;
  std::string out, err;
};

// Runs the worker in `dir` with the given arguments (already quoted for the shell).
Outcome run_worker(const ScratchDir& dir, const std::string& arguments) {
  const std::string command =
      "cd '" + (dir / "").string() + "' && exec '" PIPEFLOW_WORKER "' " + arguments + " 2>stderr.txt";
  Outcome outcome;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) throw std::runtime_error("cannot start the worker");
  char buffer[4096];
  for (std::size_t n; (n = fread(buffer, 1, sizeof buffer, pipe)) > 0;) outcome.out.append(buffer, n);
  const int status = pclose(pipe);
  EXPECT_TRUE(WIFEXITED(status)) << "the worker crashed: " << command;  // a signal is a crash
  outcome.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  std::ifstream err(dir / "stderr.txt");
  outcome.err.assign(std::istreambuf_iterator<char>(err), {});
  return outcome;
}

google::protobuf::Struct parse_json(const std::string& json) {
  google::protobuf::Struct parsed;
  EXPECT_TRUE(google::protobuf::util::JsonStringToMessage(json, &parsed).ok()) << json;
  return parsed;
}

const google::protobuf::Value& field(const google::protobuf::Struct& s, const std::string& name) {
  static const google::protobuf::Value missing;
  const auto it = s.fields().find(name);
  EXPECT_NE(it, s.fields().end()) << "no " << name;
  return it == s.fields().end() ? missing : it->second;
}

// --json is v1::RunSummary in protobuf's JSON mapping: it parses as the message, with no field unknown.
v1::RunSummary parse_summary(const std::string& json) {
  v1::RunSummary summary;
  const auto status = google::protobuf::util::JsonStringToMessage(json, &summary);
  EXPECT_TRUE(status.ok()) << status.ToString() << '\n' << json;
  return summary;
}

const v1::DerivedValue& derived(const v1::RunSummary& summary, const std::string& group, const std::string& name) {
  static const v1::DerivedValue missing;
  for (const v1::DerivedValue& d : summary.derived())
    if (d.group() == group && d.name() == name) return d;
  ADD_FAILURE() << "no derived value " << group << "." << name;
  return missing;
}

TEST(Cli, RunsASceneAndPrintsTheJsonSummary) {
  ScratchDir dir;
  dir.write("tiny.scene", testing::kTinyFlowScene);
  const Outcome run = run_worker(dir, "run tiny.scene --json");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const v1::RunSummary summary = parse_summary(run.out);
  EXPECT_EQ(summary.particles(), 30u);
  const double timestep = summary.timestep();
  EXPECT_NEAR(timestep, 6.0e-7, 0.01e-7);
  EXPECT_EQ(summary.steps(), static_cast<std::uint64_t>(std::llround(0.002 / timestep)));
  EXPECT_NEAR(summary.simulated_time(), 0.002, timestep);
  EXPECT_GT(summary.wall_time(), 0);
  // The samples and the HDF5 file take some of the time loop, the core's steps the rest.
  EXPECT_GT(summary.wall_time_outside_core(), 0);
  EXPECT_LT(summary.wall_time_outside_core(), summary.wall_time());
  EXPECT_GT(summary.particle_steps_per_second(), 0);
  // Nothing touches within 2 ms, so the packing falls freely, which velocity Verlet integrates exactly:
  // <v_z> is g times the mean time of the samples (every 0.2 ms and the last state), Q = N m <v_z> / L.
  const auto steps = static_cast<std::int64_t>(summary.steps());
  std::vector<double> sample_times;
  for (std::int64_t step = 0; step < steps; step += std::llround(0.0002 / timestep)) sample_times.push_back(step * timestep);
  sample_times.push_back(steps * timestep);
  const double mean_sample_time = std::accumulate(sample_times.begin(), sample_times.end(), 0.0) / sample_times.size();
  EXPECT_NEAR(summary.mean_axial_velocity(), 9.81 * mean_sample_time, 1e-12);
  const double mass = 4.0 / 3 * M_PI * std::pow(0.6e-3, 3) * 2650;
  EXPECT_NEAR(summary.mass_flux(), 30 * mass * summary.mean_axial_velocity() / 0.01, 1e-15);
  EXPECT_FALSE(summary.jammed());
  EXPECT_FALSE(summary.has_jam_time());
  EXPECT_GT(summary.neighbor_rebuilds(), 0u);
  EXPECT_EQ(std::vector<std::string>(summary.effects().begin(), summary.effects().end()),
            (std::vector<std::string>{"hertz", "wall", "damping:viscoelastic", "friction:cap_total", "rotation",
                                      "gravity"}));
  EXPECT_NEAR(derived(summary, "particle_particle", "a_n").number(), 7.3124e-6, 1e-10);
  EXPECT_EQ(derived(summary, "particle_particle", "a_n").unit(), "s");
  EXPECT_EQ(derived(summary, "", "slabs").count(), 8);
  // Fields at their defaults are printed too, so that scripts need no defaults.
  const google::protobuf::Struct json = parse_json(run.out);
  for (const char* name : {"mass_flux_z0", "mass_flux_z0_sigma", "jammed", "stopped_early", "startup_effects"})
    field(json, name);
  // The output file agrees with the summary.
  const runfile::RunFile file(dir / "tiny.h5");
  EXPECT_EQ(file.read(runfile::snapshot(runfile::kPosition).value()).shape.at(1), 30u);
  // Without a terminal the progress bar writes one line per tenth of the run.
  EXPECT_NE(run.err.find("100% [########################] t = 0.002"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find(" 50% ["), std::string::npos) << run.err;
}

TEST(Cli, PrintsAReadableSummaryAndTakesOverrides) {
  ScratchDir dir;
  dir.write("tiny.scene", testing::kTinyFlowScene);
  const Outcome run =
      run_worker(dir, "run --set material.friction=0 tiny.scene --set run.duration=0.001 --out other.h5");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.out.find("particles                   30"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("jammed                      no"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("effects                     hertz wall damping:viscoelastic gravity"),
            std::string::npos)
      << run.out;  // no friction: no tangential or rotation work
  EXPECT_NE(run.out.find("output                      other.h5\n"), std::string::npos) << run.out;
  EXPECT_TRUE(std::filesystem::exists(dir / "other.h5"));
}

// One --set shortens a run whose settle time would fall after its end: the settle time is scaled with it,
// said on stderr, and is what the run used.
TEST(Cli, ShorteningTheRunTakesOneSet) {
  ScratchDir dir;
  std::string scene = testing::kTinyFlowScene;
  scene.replace(scene.find("measure {"), 9, "measure { settle_time: 0.0015");
  dir.write("phased.scene", scene);
  const Outcome run = run_worker(dir, "run phased.scene --set run.duration=0.001 --json");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.err.find("measure.settle_time = 0.0015 s does not fit in run.duration = 0.001 s: scaled with it to "
                         "0.00075 s"),
            std::string::npos)
      << run.err;
  EXPECT_DOUBLE_EQ(parse_summary(run.out).settle_time(), 0.00075);
}

std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), {}};
}

// The XDMF for ParaView beside the run file (its content is held to what ParaView reads in
// tests/runfile/xdmf_test.py), and the same again from `xdmf` for a run file without one.
TEST(Cli, WritesAnXdmfBesideTheRunFileAndForRunFilesWithoutOne) {
  ScratchDir dir;
  dir.write("tiny.scene", testing::kTinyFlowScene);
  std::filesystem::create_directory(dir / "runs");
  const Outcome run = run_worker(dir, "run tiny.scene --out runs/tiny.h5");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.out.find("\n  output                      runs/tiny.h5\n  for ParaView                runs/tiny.xdmf2\n"),
            std::string::npos)
      << run.out;
  const std::string xdmf = read_file(dir / "runs/tiny.xdmf2");
  // The run file by its name alone, so that the pair can be moved together.
  EXPECT_NE(xdmf.find(">tiny.h5:/particles/grains/position/value<"), std::string::npos) << xdmf;
  EXPECT_FALSE(std::filesystem::exists(dir / "runs/tiny.xdmf2.partial"));

  std::filesystem::remove(dir / "runs/tiny.xdmf2");
  const Outcome exported = run_worker(dir, "xdmf runs/tiny.h5");
  ASSERT_EQ(exported.exit_code, 0) << exported.err;
  EXPECT_EQ(exported.out, "runs/tiny.xdmf2\n");
  EXPECT_EQ(read_file(dir / "runs/tiny.xdmf2"), xdmf);

  const Outcome not_a_run_file = run_worker(dir, "xdmf tiny.scene");
  EXPECT_EQ(not_a_run_file.exit_code, 2);
  EXPECT_NE(not_a_run_file.err.find("bad run file: tiny.scene is not an HDF5 file"), std::string::npos)
      << not_a_run_file.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "tiny.xdmf2"));
}

TEST(Cli, ReadsJsonScenes) {
  ScratchDir dir;
  dir.write("tiny.json",
            R"({"particles": {"count": 5}, "pipe": {"length": 0.01}, "run": {"duration": 0.0005}})");
  const Outcome run = run_worker(dir, "run tiny.json --json");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(parse_summary(run.out).particles(), 5u);
}

// A bad scene: exit 2, a message that names the field, no output file.
struct BadScene {
  const char* name;
  const char* scene;      // file content ("" for the tiny flow)
  const char* arguments;  // after the scene file
  const char* says;
};

void PrintTo(const BadScene& c, std::ostream* out) { *out << c.name; }

class CliRejects : public ::testing::TestWithParam<BadScene> {};

TEST_P(CliRejects, WithExitCode2) {
  ScratchDir dir;
  dir.write("bad.scene", *GetParam().scene ? GetParam().scene : testing::kTinyFlowScene);
  const Outcome run = run_worker(dir, std::string("run bad.scene ") + GetParam().arguments);
  EXPECT_EQ(run.exit_code, 2) << run.err;
  EXPECT_NE(run.err.find(GetParam().says), std::string::npos) << run.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "bad.h5"));
}

const BadScene kBadScenes[] = {
    {"malformed_file", "particles { fill_fraction: 0.15 }\nrun { duration: 0.1 ]\n", "", "bad.scene:2:"},
    {"unknown_field", "particles { fill_fraction: 0.15 colour: 3 }\n", "", "bad.scene:1:"},
    {"nan", "", "--set particles.density=nan", "particles.density: is nan; must be a finite number"},
    {"negative_size", "", "--set pipe.length=-0.1",
     "pipe.length: is -0.1 m; must be at least 4 particle diameters"},
    {"unplaceable_fill_fraction", "", "--set particles.fill_fraction=0.5", "particles: could place only"},
    {"beads_larger_than_pipe", "",
     "--set texture.helix.wavelength=0.005 --set texture.helix.bead_diameter_ratio=1.2",
     "texture.helix.bead_diameter_ratio: is 1.2; must lie in (0, 1 - d/D)"},
    {"timestep_past_the_limit", "", "--set run.timestep=1e-5", "run.timestep: is 1e-05 s; must be at most"},
    {"unknown_override", "", "--set pipe.diameter_ration=3", "pipe.diameter_ration: unknown field"},
};

INSTANTIATE_TEST_SUITE_P(Scenes, CliRejects, ::testing::ValuesIn(kBadScenes),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(Cli, RejectsAMissingSceneFileWithExitCode2) {
  ScratchDir dir;
  const Outcome run = run_worker(dir, "run nowhere.scene");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("nowhere.scene: cannot read the scene file"), std::string::npos) << run.err;
}

TEST(Cli, UsageErrorsExitWith2) {
  ScratchDir dir;
  EXPECT_EQ(run_worker(dir, "run").exit_code, 2);
  const Outcome mistyped = run_worker(dir, "rnu x.scene");
  EXPECT_EQ(mistyped.exit_code, 2);
  EXPECT_NE(mistyped.err.find("unknown command 'rnu'; did you mean 'run'?"), std::string::npos) << mistyped.err;
  EXPECT_EQ(run_worker(dir, "run --help").exit_code, 0);
}

// 2, as in pipeflow-server and pipeflow (common/exit_codes.h): the worker's usage errors used to exit 1.
TEST(Cli, ServeAndRunOptionErrorsExitWith2) {
  ScratchDir dir;
  const Outcome no_server = run_worker(dir, "serve");
  EXPECT_EQ(no_server.exit_code, 2) << no_server.err;
  EXPECT_NE(no_server.err.find("--server"), std::string::npos) << no_server.err;
  EXPECT_EQ(run_worker(dir, "serve --server 127.0.0.1:1 --threads 0").exit_code, 2);
  EXPECT_EQ(run_worker(dir, "run x.scene --no-such-option").exit_code, 2);
}

// serve refuses a token file its group or others may read before it connects (exit 2, the file and the
// chmod that fixes it named); an unreadable one is bad input too.
TEST(Cli, ServeRefusesATokenFileOthersMayRead) {
  ScratchDir dir;
  const std::filesystem::path token = dir.write("worker.token", "worker-secret\n");
  std::filesystem::permissions(token, std::filesystem::perms::owner_read | std::filesystem::perms::owner_write |
                                          std::filesystem::perms::group_read);
  const Outcome refused = run_worker(dir, "serve --server 127.0.0.1:1 --token-file worker.token");
  EXPECT_EQ(refused.exit_code, 2) << refused.err;
  EXPECT_NE(refused.err.find("the token file worker.token is open to others than its owner (mode 0640)"),
            std::string::npos)
      << refused.err;
  EXPECT_NE(refused.err.find("chmod 600 worker.token"), std::string::npos) << refused.err;

  dir.write("empty.token", "\n");
  std::filesystem::permissions(dir / "empty.token", std::filesystem::perms::owner_read | std::filesystem::perms::owner_write);
  const Outcome empty = run_worker(dir, "serve --server 127.0.0.1:1 --token-file empty.token");
  EXPECT_EQ(empty.exit_code, 2) << empty.err;
  EXPECT_NE(empty.err.find("the token file empty.token is empty"), std::string::npos) << empty.err;
}

TEST(Cli, AnExplodingCollisionExitsWith3NamingTimeBodyAndReason) {
  // Head-on at +-150 m/s: the overlap passes the limit within a few steps.
  ScratchDir dir;
  dir.write("collision.scene", R"(
particles {
  bodies { position { x: -0.001 z: 0.005 } velocity { x: 150 } }
  bodies { position { x: 0.001 z: 0.005 } velocity { x: -150 } }
}
pipe { diameter_ratio: 4 length: 0.01 }
run { duration: 0.0001 gravity: 0 }
measure { sample_interval: 0.00001 }
)");
  const Outcome run = run_worker(dir, "run collision.scene");
  EXPECT_EQ(run.exit_code, 3) << run.err;
  EXPECT_NE(run.err.find("at t = "), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("body "), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("overlap"), std::string::npos) << run.err;
  // What was written so far stays under the partial name; the final name never appears.
  EXPECT_FALSE(std::filesystem::exists(dir / "collision.h5"));
  // It is a complete file, holding the samples so far and the state that failed.
  const runfile::RunFile partial(dir / "collision.h5.partial");
  EXPECT_GT(partial.read(runfile::observable(runfile::kKineticEnergyTranslational).value()).values.size(), 0u);
  const std::vector<double> steps = partial.read(runfile::snapshot(runfile::kPosition).step()).values;
  ASSERT_EQ(steps.size(), 1u);  // snapshot_interval 0: only the last state, here the one that failed
  EXPECT_GT(steps.back(), 0);
}

TEST(Cli, VersionNamesTheReleaseAndTheCodeIdentity) {
  ScratchDir dir;
  const Outcome version = run_worker(dir, "--version");
  EXPECT_EQ(version.exit_code, 0) << version.err;
  EXPECT_TRUE(version.out.starts_with("pipeflow-worker 0.1.0 (code 0.1.0+")) << version.out;
  EXPECT_EQ(version.out.size(), std::string("pipeflow-worker 0.1.0 (code 0.1.0+0123456789abcdef)\n").size())
      << version.out;
}

TEST(Cli, ASignalStopsTheRunWithItsStateAndResumeFinishesItBitwise) {
  ScratchDir dir;
  const std::string scene = std::string(PIPEFLOW_EXAMPLES_DIR) + "/df2.5-jamming-short.scene";
  const std::string sets = " --set run.duration=0.45 --set measure.snapshot_interval=0.05 --set measure.settle_time=0.35";
  const Outcome whole = run_worker(dir, "run '" + scene + "' --out whole.h5 --json" + sets);
  ASSERT_EQ(whole.exit_code, 0) << whole.err;

  // SIGTERM half a second in (the run takes seconds): exit 4, the state saved beside the output.
  const std::string command = "cd '" + (dir / "").string() + "' && { '" PIPEFLOW_WORKER "' run '" + scene +
                              "' --out cut.h5" + sets + " 2>stderr.txt & pid=$!; sleep 0.5; kill -TERM $pid; wait $pid; }";
  const int status = std::system(command.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), 4) << "the run was not stopped by the signal";
  EXPECT_FALSE(std::filesystem::exists(dir / "cut.h5"));
  ASSERT_TRUE(std::filesystem::exists(dir / "cut.state.h5"));

  const Outcome resumed = run_worker(dir, "run --resume cut.state.h5 --json");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  expect_same_datasets(dir / "whole.h5", dir / "cut.h5");
  v1::RunSummary a = parse_summary(whole.out), b = parse_summary(resumed.out);
  for (v1::RunSummary* s : {&a, &b}) {
    s->clear_wall_time();
    s->clear_wall_time_outside_core();
    s->clear_particle_steps_per_second();
  }
  EXPECT_EQ(a.SerializeAsString(), b.SerializeAsString());

  // A scene and a state at once, or neither, is a usage error.
  EXPECT_EQ(run_worker(dir, "run '" + scene + "' --resume cut.state.h5").exit_code, 2);
  EXPECT_EQ(run_worker(dir, "run").exit_code, 2);
  const Outcome not_a_state = run_worker(dir, "run --resume whole.h5");
  EXPECT_EQ(not_a_state.exit_code, 2);
  EXPECT_NE(not_a_state.err.find("not a checkpoint"), std::string::npos) << not_a_state.err;
}

TEST(Cli, SavedSceneStartsANewRunWhereTheFirstEnded) {
  ScratchDir dir;
  dir.write("tiny.scene", testing::kTinyFlowScene);
  const Outcome first = run_worker(dir, "run tiny.scene --out first.h5 --save-scene state.scene");
  ASSERT_EQ(first.exit_code, 0) << first.err;
  EXPECT_NE(first.out.find("\n  output                      first.h5\n  saved scene                 state.scene\n"),
            std::string::npos)
      << first.out;

  const v1::Scene state = scene::read_scene_file(dir / "state.scene");
  ASSERT_EQ(state.particles().bodies_size(), 30);
  EXPECT_FALSE(state.particles().has_fill_fraction());
  EXPECT_FALSE(state.run().has_startup());

  const Outcome second = run_worker(dir, "run state.scene --out second.h5 --set run.duration=0.0005 --json");
  ASSERT_EQ(second.exit_code, 0) << second.err;
  EXPECT_EQ(parse_summary(second.out).particles(), 30u);

  // The second run starts exactly where the first ended.
  const runfile::RunFile::Array end = runfile::RunFile(dir / "first.h5").read(runfile::snapshot(runfile::kPosition).value());
  const runfile::RunFile::Array start = runfile::RunFile(dir / "second.h5").read(runfile::snapshot(runfile::kPosition).value());
  const runfile::RunFile::Array end_v = runfile::RunFile(dir / "first.h5").read(runfile::snapshot(runfile::kVelocity).value());
  const runfile::RunFile::Array start_v = runfile::RunFile(dir / "second.h5").read(runfile::snapshot(runfile::kVelocity).value());
  const std::size_t row = 30 * 3, last = end.values.size() - row;
  for (std::size_t k = 0; k < row; ++k) {
    EXPECT_EQ(start.values[k], end.values[last + k]) << k;
    EXPECT_EQ(start_v.values[k], end_v.values[last + k]) << k;
  }
}

}  // namespace
}  // namespace pipeflow::worker
