// pipeflow cancel ID: cancels a job, or every unfinished job of a sweep.
#include <iostream>
#include <memory>

#include "commands.h"
#include "connection.h"
#include "naming.h"
#include "output.h"

namespace pipeflow::client {

namespace {
struct CancelOptions {
  std::string id;
  OutputFormat format = OutputFormat::table;
};

void run_cancel(const ClientOptions& client, const CancelOptions& options) {
  v1::CancelRequest request;
  Connection connection(client);
  request.set_id(id_or_sweep_name(connection, options.id));
  const auto response = connection.call(&v1::Pipeflow::StubInterface::Cancel, request);
  print_response(std::cout, response, {{"id"}, {"cancelled"}}, {request.id(), std::uint64_t{response.cancelled()}},
                 options.format);
}
}  // namespace

void add_cancel_command(CLI::App& app, const ClientOptions& client) {
  auto options = std::make_shared<CancelOptions>();
  CLI::App* cancel = app.add_subcommand(
      "cancel", "Cancel a job, or every unfinished job of a sweep (a running one at its next heartbeat)");
  cancel->add_option("id", options->id, "Job or sweep id, e.g. j42 or s3, or a sweep's name")->required();
  add_output_option(*cancel, options->format);
  cancel->callback([&client, options] { run_cancel(client, *options); });
}

}  // namespace pipeflow::client
