#include "run_command.h"

#include <unistd.h>

#include <iostream>
#include <memory>

#include "local_run.h"
#include "scene/scene_file.h"
#include "summary/run_summary.h"

namespace pipeflow::worker {

namespace {
struct RunOptions {
  std::string scene;
  std::vector<std::string> overrides;
  std::string output;  // default: the scene's name with .h5, in the current directory
  bool json = false;
  std::string save_state;
};

void run_scene(const RunOptions& options) {
  v1::Scene given = scene::read_scene_file(options.scene);
  for (const std::string& assignment : options.overrides) scene::apply_override(given, assignment);
  const scene::PreparedScene prepared = scene::prepare_scene(given);

  LocalRunOptions run;
  run.output = options.output.empty()
                   ? std::filesystem::path(options.scene).filename().replace_extension(".h5")
                   : std::filesystem::path(options.output);
  if (!options.save_state.empty()) run.save_state = options.save_state;
  run.origin = options.scene;
  run.log = &std::cerr;
  run.interactive = isatty(STDERR_FILENO) != 0;
  const v1::RunSummary summary = run_local(prepared, run);
  // The files are facts of this run, not of its summary: the text names them after it; the JSON is the
  // summary alone, as the server stores it, and the caller knows the files (--out or the scene's name).
  if (options.json) {
    std::cout << summary::to_json(summary) << std::flush;
    return;
  }
  std::cout << "pipeflow run summary\n" << summary::to_text(summary);
  std::cout << summary::text_row("output", run.output.string());
  if (run.save_state) std::cout << summary::text_row("saved state", run.save_state->string());
  std::cout << std::flush;
}
}  // namespace

void add_run_command(CLI::App& app) {
  auto options = std::make_shared<RunOptions>();
  CLI::App* run = app.add_subcommand("run", "Run one scene on this machine and write its HDF5 (H5MD) file");
  run->add_option("scene", options->scene, "Scene file: protobuf text format or JSON")->required();
  run->add_option("--set", options->overrides,
                  "Override a field: path=value, e.g. pipe.diameter_ratio=4 (repeatable)")
      ->allow_extra_args(false);  // one path=value per --set, so that a scene after it stays the scene
  run->add_option("--out", options->output, "HDF5 output file (default: the scene's name with .h5)");
  run->add_flag("--json", options->json, "Print the summary as JSON");
  run->add_option("--save-state", options->save_state,
                  "Write the final state as a scene with explicit bodies");
  run->callback([options] { run_scene(*options); });
}

}  // namespace pipeflow::worker
