#pragma once
// The `xdmf` subcommand: the XDMF description beside run files written before it (runfile/xdmf_writer.h).
#include <CLI/CLI.hpp>

namespace pipeflow::worker {

void add_xdmf_command(CLI::App& app);

}  // namespace pipeflow::worker
