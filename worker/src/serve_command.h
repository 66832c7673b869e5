#pragma once
#include <CLI/CLI.hpp>

namespace pipeflow::worker {

// `pipeflow-worker serve --server ADDR [--threads T]`: pulls jobs from a pipeflow-server and runs them.
void add_serve_command(CLI::App& app);

}  // namespace pipeflow::worker
