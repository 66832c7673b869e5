// pipeflow retry ID: requeues a failed or cancelled job, or all of them in a sweep.
#include <iostream>
#include <memory>

#include "commands.h"
#include "connection.h"
#include "naming.h"
#include "output.h"

namespace pipeflow::client {

namespace {
struct RetryOptions {
  std::string id;
  OutputFormat format = OutputFormat::table;
};

void run_retry(const ClientOptions& client, const RetryOptions& options) {
  v1::RetryRequest request;
  Connection connection(client);
  request.set_id(id_or_sweep_name(connection, options.id));
  const auto response = connection.call(&v1::Pipeflow::StubInterface::Retry, request);
  print_response(std::cout, response, {{"id"}, {"requeued"}}, {request.id(), std::uint64_t{response.requeued()}},
                 options.format);
}
}  // namespace

void add_retry_command(CLI::App& app, const ClientOptions& client) {
  auto options = std::make_shared<RetryOptions>();
  CLI::App* retry = app.add_subcommand(
      "retry", "Requeue a failed or cancelled job with its attempts reset, or all such jobs of a sweep");
  retry->add_option("id", options->id, "Job or sweep id, e.g. j42 or s3, or a sweep's name")->required();
  add_output_option(*retry, options->format);
  retry->callback([&client, options] { run_retry(client, *options); });
}

}  // namespace pipeflow::client
