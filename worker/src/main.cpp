// pipeflow-worker: runs DEM simulations of granular flow in vertical pipes. Each subcommand lives in
// its own file; main maps errors to the exit codes the three programs share (common/exit_codes.h):
// 0 done, 2 bad input (usage, a bad scene, a token or certificate file it cannot use, a file that is not
// a run file), 3 numerically unstable, 4 interrupted (run), 1 other.
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <iostream>

#include "common/command_line.h"
#include "common/exit_codes.h"
#include "common/text_file.h"
#include "dem/errors.h"
#include "identity/code_identity.h"
#include "logging/logging.h"
#include "run_command.h"
#include "runfile/checkpoint.h"
#include "runfile/run_file.h"
#include "serve_command.h"
#include "scene/scene_error.h"
#include "xdmf_command.h"

namespace {
using pipeflow::ExitCode;
using pipeflow::exit_status;

// The error that ends the program: a log line once serve set up its log (perhaps a file), else plain.
void report(const std::string& message) {
  if (pipeflow::logging::logging_is_set_up()) spdlog::error("{}", message);
  else std::cerr << message << '\n';
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"pipeflow-worker: DEM simulations of granular flow in vertical pipes"};
  app.require_subcommand(1);
  app.set_version_flag("--version", pipeflow::version_text("pipeflow-worker"));
  app.fallthrough();  // --version also after a subcommand, as the client takes it
  pipeflow::worker::add_run_command(app);
  pipeflow::worker::add_serve_command(app);
  pipeflow::worker::add_xdmf_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::RuntimeError& e) {
    return e.get_exit_code();  // a subcommand's own exit status (run: interrupted)
  } catch (const CLI::ParseError& e) {
    if (const auto unknown = pipeflow::unknown_subcommand(app)) {
      std::cerr << "pipeflow-worker: " << *unknown << "\nRun with --help for more information.\n";
      return exit_status(ExitCode::bad_input);
    }
    return app.exit(e) == 0 ? exit_status(ExitCode::ok)
                            : exit_status(ExitCode::bad_input);  // --help is a success, usage errors are not
  } catch (const pipeflow::scene::SceneError& e) {
    report(e.what());
    return exit_status(ExitCode::bad_input);
  } catch (const pipeflow::runfile::CheckpointError& e) {
    report("bad state: " + std::string(e.what()));
    return exit_status(ExitCode::bad_input);
  } catch (const pipeflow::runfile::RunFileError& e) {
    report("bad run file: " + std::string(e.what()));  // xdmf of a file that is not a run file
    return exit_status(ExitCode::bad_input);
  } catch (const pipeflow::dem::ConfigError& e) {
    report("bad scene: " + std::string(e.what()));
    return exit_status(ExitCode::bad_input);
  } catch (const pipeflow::InputFileError& e) {
    report("error: " + std::string(e.what()));  // a token or certificate file it cannot use
    return exit_status(ExitCode::bad_input);
  } catch (const pipeflow::dem::InstabilityError& e) {
    report(e.what());  // names the time, the body and the reason
    return exit_status(ExitCode::unstable);
  } catch (const std::exception& e) {
    report("error: " + std::string(e.what()));
    return exit_status(ExitCode::other);
  }
  return exit_status(ExitCode::ok);
}
