#include "run_command.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>

#include "common/command_line.h"
#include "common/exit_codes.h"
#include "common/usable_cores.h"
#include "local_run.h"
#include "pipeflow/v1/json_mapping.h"
#include "runfile/checkpoint.h"
#include "runfile/xdmf_writer.h"
#include "scene/scene_file.h"
#include "stop_signals.h"
#include "summary/run_summary.h"

namespace pipeflow::worker {

namespace {
struct RunOptions {
  std::string scene;
  std::vector<std::string> overrides;
  std::string output;  // default: the scene's (or the state's) name with .h5, in the current directory
  bool json = false;
  std::string save_scene;
  std::string save_state;  // default: the output's name with .state.h5
  std::string resume;
  std::optional<double> stop_at;
  int threads = usable_cores();
};

// A run cannot be interrupted mid-step, so stops wait for the next pause point.
class LocalPauses : public RunPauses {
 public:
  explicit LocalPauses(std::optional<double> stop_at) : stop_at_(stop_at) {}
  Action at_pause_point(const dem::Simulation& sim) override {
    return stop_requested() || (stop_at_ && sim.time() >= *stop_at_) ? Action::pause : Action::go_on;
  }
  void checkpoint_written(const dem::Simulation& sim, const Written& written) override {
    std::fprintf(stderr, "\nstopped at t = %.6g s (step %lld); the state, %.3g MB, written in %.3g s\n", sim.time(),
                 static_cast<long long>(sim.step()), static_cast<double>(written.bytes) / 1e6, written.seconds);
  }

 private:
  std::optional<double> stop_at_;
};

// The state's default name beside the output, and the output's default name beside a state.
constexpr std::string_view kStateSuffix = ".state.h5";
std::filesystem::path state_path_for(const std::filesystem::path& output) {
  return std::filesystem::path(output).replace_extension().string() + std::string(kStateSuffix);
}
std::filesystem::path output_path_for_state(const std::filesystem::path& state) {
  const std::string name = state.filename().string();
  if (name.size() > kStateSuffix.size() && name.ends_with(kStateSuffix))
    return name.substr(0, name.size() - kStateSuffix.size()) + ".h5";
  return std::filesystem::path(name).replace_extension(".run.h5");
}

int run_scene(const RunOptions& options) {
  std::optional<scene::PreparedScene> prepared;
  if (!options.resume.empty()) {
    const runfile::CheckpointInfo info = runfile::read_checkpoint_info(options.resume);
    prepared.emplace(scene::prepare_resolved(scene::parse_scene(info.scene_given, options.resume, false),
                                             scene::parse_scene(info.scene_resolved, options.resume, false)));
  } else {
    v1::Scene given = scene::read_scene_file(options.scene);
    for (const std::string& note : scene::apply_overrides(given, options.overrides)) std::cerr << note << '\n';
    prepared.emplace(scene::prepare_scene(given));
  }

  LocalRunOptions run;
  run.output = !options.output.empty() ? std::filesystem::path(options.output)
               : options.resume.empty() ? std::filesystem::path(options.scene).filename().replace_extension(".h5")
                                        : output_path_for_state(options.resume);
  if (!options.save_scene.empty()) run.save_scene = options.save_scene;
  if (!options.resume.empty()) run.resume = options.resume;
  run.checkpoint = options.save_state.empty() ? state_path_for(run.output) : std::filesystem::path(options.save_state);
  LocalPauses pauses(options.stop_at);
  run.pauses = &pauses;
  run.origin = options.resume.empty() ? options.scene : options.resume;
  run.log = &std::cerr;
  run.interactive = isatty(STDERR_FILENO) != 0;
  run.threads = options.threads;
  install_stop_signals();
  const std::optional<v1::RunSummary> summary = run_local(*prepared, run);
  if (!summary) {
    std::cerr << "the state is in " << run.checkpoint.string() << "\ngo on with: pipeflow-worker run --resume "
              << run.checkpoint.string() << (options.output.empty() ? "" : " --out " + options.output) << '\n';
    return exit_status(ExitCode::interrupted);
  }
  const std::optional<std::filesystem::path> xdmf = runfile::write_xdmf_beside(run.output, std::cerr);
  // The files are facts of this run, not of its summary: the text names them after it; the JSON is the
  // summary alone, as the server stores it, and the caller knows the files (--out or the scene's name).
  if (options.json) {
    std::cout << to_json(*summary) << std::endl;
    return exit_status(ExitCode::ok);
  }
  std::cout << "pipeflow run summary\n" << summary::to_text(*summary);
  std::cout << summary::text_row("output", run.output.string());
  if (run.save_scene) std::cout << summary::text_row("saved scene", run.save_scene->string());
  if (xdmf) std::cout << summary::text_row("for ParaView", xdmf->string());
  std::cout << std::flush;
  return exit_status(ExitCode::ok);
}
}  // namespace

void add_run_command(CLI::App& app) {
  auto options = std::make_shared<RunOptions>();
  CLI::App* run = app.add_subcommand(
      "run", "Run one scene on this machine and write its HDF5 (H5MD) file, with an XDMF file beside it for "
             "ParaView. SIGINT or SIGTERM stops it at the next pause point with its exact state saved "
             "(exit 4), which --resume continues bit for bit");
  CLI::Option* scene = run->add_option("scene", options->scene, "Scene file: protobuf text format or JSON");
  CLI::Option* set = run->add_option("--set", options->overrides,
                                     "Override a field: path=value, e.g. pipe.diameter_ratio=4 (repeatable)")
                         ->allow_extra_args(false);  // one path=value per --set, so that a scene after it stays the scene
  run->add_option("--out", options->output,
                  "HDF5 output file (default: the scene's name with .h5; resuming NAME.state.h5: NAME.h5)");
  run->add_flag("--json", options->json, "Print the summary as JSON");
  run->add_option("--threads", options->threads,
                  "Threads to run on (default: the cores this process may use), at most one per 500 spheres; the "
                  "result is the same to the bit for any number, and a team stalled by other work gives way to a "
                  "smaller one or to one thread. Several runs at once on one machine: give each its share of the "
                  "cores (README Threads)")
      ->check(CLI::Range(1, 1024))
      ->capture_default_str();
  run->add_option("--save-state", options->save_state,
                  "Where a stopped run saves its exact state, a checkpoint (default: the output's name with "
                  ".state.h5)");
  CLI::Option* resume = run->add_option("--resume", options->resume,
                                        "Go on from a saved state (its scene is in it): bitwise the run that did "
                                        "not stop")
                            ->check(CLI::ExistingFile);
  run->add_option("--stop-at", options->stop_at,
                  "Stop at the first pause point (every 100 steps) at or after this simulated time, in s, with the "
                  "state saved")
      ->check(pipeflow::kNonNegativeNumber);
  run->add_option("--save-scene", options->save_scene,
                  "Write the final state as a scene with explicit bodies, a start for other runs (contact "
                  "history not kept)");
  resume->excludes(scene)->excludes(set);
  run->callback([options, scene, resume] {
    if (scene->count() == 0 && resume->count() == 0)
      throw CLI::RequiredError("a scene file or --resume STATE");
    const int status = run_scene(*options);
    if (status != exit_status(ExitCode::ok)) throw CLI::RuntimeError(status);
  });
}

}  // namespace pipeflow::worker
