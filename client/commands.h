#pragma once
// The subcommands, one file each. Each reads the global options only when it runs, after parsing.
#include <CLI/CLI.hpp>

#include "client_options.h"

namespace pipeflow::client {

void add_submit_command(CLI::App& app, const ClientOptions& client);
void add_sweep_command(CLI::App& app, const ClientOptions& client);
void add_jobs_command(CLI::App& app, const ClientOptions& client);
void add_sweeps_command(CLI::App& app, const ClientOptions& client);
void add_show_command(CLI::App& app, const ClientOptions& client);
void add_cancel_command(CLI::App& app, const ClientOptions& client);
void add_retry_command(CLI::App& app, const ClientOptions& client);
void add_delete_command(CLI::App& app, const ClientOptions& client);
void add_get_command(CLI::App& app, const ClientOptions& client);
void add_study_command(CLI::App& app, const ClientOptions& client);
void add_watch_command(CLI::App& app, const ClientOptions& client);
void add_plot_command(CLI::App& app, const ClientOptions& client);
void add_tradeoff_command(CLI::App& app, const ClientOptions& client);
void add_ping_command(CLI::App& app, const ClientOptions& client);

}  // namespace pipeflow::client
