// pipeflow ping [--wait SECONDS]: whether the server answers this client (its address, TLS and token),
// waiting for it to come up: what a script runs after starting pipeflow-server in the background.
#include <iostream>
#include <memory>
#include <thread>

#include "commands.h"
#include "common/command_line.h"
#include "connection.h"
#include "output.h"
#include "status_display.h"

namespace pipeflow::client {

namespace {
using Clock = std::chrono::system_clock;
constexpr auto kRetryPause = std::chrono::milliseconds(200);

struct PingOptions {
  double wait = 0;  // s; 0: one try
};

// The cheapest call the client service answers (one job, or none), with the client's token.
grpc::Status ping_once(Connection& connection, Clock::time_point deadline) {
  v1::ListJobsRequest request;
  request.set_page_size(1);
  v1::ListJobsResponse response;
  return connection.try_call(&v1::Pipeflow::StubInterface::ListJobs, request, response, deadline);
}

void run_ping(const ClientOptions& client, const PingOptions& options) {
  Connection connection(client);
  const auto until =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options.wait));
  while (true) {
    const grpc::Status status = ping_once(connection, std::max(Clock::now() + connection.timeout(), until));
    if (status.ok()) {
      std::cerr << "pipeflow-server at " << client.server << " answers\n";
      return;
    }
    // Only a server not (yet) there is waited for; one that refuses this client says so at once.
    if (!unanswered(status) || Clock::now() + kRetryPause >= until) {
      if (!unanswered(status) || options.wait == 0) throw RpcError(status);
      throw ClientError(ExitCode::unreachable,
                        formatted("no answer from %s within --wait %g s (is pipeflow-server running there? --server or "
                                  "PIPEFLOW_SERVER); the last try: %s: %s",
                                  client.server.c_str(), options.wait,
                                  std::string(code_name(status.error_code())).c_str(), status.error_message().c_str()));
    }
    std::this_thread::sleep_for(kRetryPause);
  }
}
}  // namespace

void add_ping_command(CLI::App& app, const ClientOptions& client) {
  auto options = std::make_shared<PingOptions>();
  CLI::App* ping = app.add_subcommand(
      "ping", "Check that the server answers (address, TLS, token): exit 0, or 5 when it cannot be reached");
  ping->add_option("--wait", options->wait,
                   "Try again for up to this many seconds while the server cannot be reached (it is starting)")
      ->check(pipeflow::kNonNegativeNumber);
  ping->callback([&client, options] { run_ping(client, *options); });
}

}  // namespace pipeflow::client
