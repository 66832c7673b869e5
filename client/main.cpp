// pipeflow: the command-line client of pipeflow-server. One file per subcommand; main holds the
// global options and maps every error to an exit code (exit_codes.h).
#include <CLI/CLI.hpp>
#include <iostream>

#include "client_options.h"
#include "common/command_line.h"
#include "commands.h"
#include "errors.h"
#include "exit_codes.h"
#include "identity/code_identity.h"
#include "scene/scene_error.h"
#include "status_display.h"

namespace {
using namespace pipeflow::client;
using pipeflow::ExitCode;
using pipeflow::exit_status;
}  // namespace

int main(int argc, char** argv) {
  ClientOptions options;
  CLI::App app{"pipeflow: submit scenes and sweeps to pipeflow-server, watch them and fetch their results"};
  app.require_subcommand(1);
  app.set_version_flag("--version", pipeflow::version_text("pipeflow"));
  app.fallthrough();  // the global options may also follow the subcommand
  app.footer(kExitCodesHelp);
  app.add_option("--server", options.server,
                 "Server address, HOST:PORT, [IPV6]:PORT or unix:PATH; a HOST alone means port " +
                     std::to_string(pipeflow::kDefaultServerPort))
      ->envname("PIPEFLOW_SERVER")
      ->default_val(pipeflow::kDefaultServerAddress)
      ->transform(pipeflow::server_address_check(pipeflow::PortZero::refused, "PIPEFLOW_SERVER"));
  app.add_option("--tls-ca", options.tls_ca,
                 "PEM root certificates: connect with TLS, verifying the server by them");
  app.add_option("--token-file", options.token_file,
                 "File holding the shared secret, sent on every call as \"authorization: Bearer TOKEN\"");
  app.add_option("--timeout", options.timeout,
                 "Deadline of each call in seconds, and of a whole `get` (default 30)")
      ->check(pipeflow::kPositiveNumber);
  add_submit_command(app, options);
  add_sweep_command(app, options);
  add_jobs_command(app, options);
  add_sweeps_command(app, options);
  add_show_command(app, options);
  add_cancel_command(app, options);
  add_retry_command(app, options);
  add_delete_command(app, options);
  add_get_command(app, options);
  add_study_command(app, options);
  add_plot_command(app, options);
  add_tradeoff_command(app, options);
  add_watch_command(app, options);
  add_ping_command(app, options);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (const auto unknown = pipeflow::unknown_subcommand(app)) {
      std::cerr << "pipeflow: " << *unknown << "\nRun with --help for more information.\n";
      return exit_status(ExitCode::bad_input);
    }
    return app.exit(e) == 0 ? 0
                            : exit_status(ExitCode::bad_input);  // --help is a success, usage errors are not
  } catch (const RpcError& e) {
    print_status(std::cerr, e.status());
    const ExitCode code = exit_code_for(e.status().error_code());
    if (code == ExitCode::unreachable)
      std::cerr << "  (is pipeflow-server running at " << options.server
                << "? --server or PIPEFLOW_SERVER)\n";
    return exit_status(code);
  } catch (const ClientError& e) {
    std::cerr << "pipeflow: " << e.what() << '\n';
    return exit_status(e.exit_code());
  } catch (const pipeflow::scene::SceneError& e) {  // a scene or sweep file that cannot be read
    std::cerr << "pipeflow: " << e.what() << '\n';
    return exit_status(ExitCode::bad_input);
  } catch (const std::exception& e) {
    std::cerr << "pipeflow: " << e.what() << '\n';
    return exit_status(ExitCode::other);
  }
  return exit_status(ExitCode::ok);
}
