// pipeflow-worker: runs DEM simulations of granular flow in vertical pipes. Each subcommand lives in
// its own file; main maps errors to exit codes: 0 done, 2 bad scene, 3 numerically unstable, 1 other.
#include <CLI/CLI.hpp>

#include <iostream>

#include "dem/errors.h"
#include "run_command.h"
#include "serve_command.h"
#include "scene/scene_error.h"

namespace {
constexpr int kOtherError = 1;
constexpr int kBadScene = 2;
constexpr int kUnstable = 3;
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"pipeflow-worker: DEM simulations of granular flow in vertical pipes"};
  app.require_subcommand(1);
  pipeflow::worker::add_run_command(app);
  pipeflow::worker::add_serve_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : kOtherError;  // --help is a success, usage errors are not
  } catch (const pipeflow::scene::SceneError& e) {
    std::cerr << e.what() << '\n';
    return kBadScene;
  } catch (const pipeflow::dem::ConfigError& e) {
    std::cerr << "bad scene: " << e.what() << '\n';
    return kBadScene;
  } catch (const pipeflow::dem::InstabilityError& e) {
    std::cerr << e.what() << '\n';  // names the time, the body and the reason
    return kUnstable;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << '\n';
    return kOtherError;
  }
  return 0;
}
