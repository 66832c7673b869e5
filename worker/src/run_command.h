#pragma once
// The `run` subcommand: one scene on this machine.
#include <CLI/CLI.hpp>

namespace pipeflow::worker {

void add_run_command(CLI::App& app);

}  // namespace pipeflow::worker
