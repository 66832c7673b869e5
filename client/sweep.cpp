// pipeflow sweep SWEEP [--force] [--name NAME] [--label key=value]...: queues every point of a parameter study.
#include <iostream>
#include <memory>

#include "commands.h"
#include "connection.h"
#include "naming.h"
#include "output.h"
#include "scene/scene_file.h"

namespace pipeflow::client {

namespace {
struct SweepOptions {
  std::string sweep;
  bool force = false;
  NamingOptions naming;
  OutputFormat format = OutputFormat::table;
};

void run_sweep(const ClientOptions& client, const SweepOptions& options) {
  v1::SubmitSweepRequest request;
  scene::read_message_file(options.sweep, "sweep", *request.mutable_sweep());
  request.set_force(options.force);
  request.set_name(options.naming.name);
  set_labels(options.naming.labels, *request.mutable_labels());
  request.set_request_id(new_request_id());

  Connection connection(client);
  const auto response = connection.call_with_retries(&v1::Pipeflow::StubInterface::SubmitSweep, request);
  std::cerr << response.jobs() << " jobs, " << response.reused() << " reused\n";
  if (options.format == OutputFormat::table)
    std::cout << response.sweep_id() << '\n';
  else
    print_response(std::cout, response, {{"id"}, {"jobs"}, {"reused"}},
                   {response.sweep_id(), std::uint64_t{response.jobs()}, std::uint64_t{response.reused()}},
                   options.format);
}
}  // namespace

void add_sweep_command(CLI::App& app, const ClientOptions& client) {
  auto options = std::make_shared<SweepOptions>();
  CLI::App* sweep =
      app.add_subcommand("sweep", "Queue a sweep (a base scene and axes of values); prints its id");
  sweep->add_option("sweep", options->sweep, "Sweep file (pipeflow.v1.Sweep): protobuf text format or JSON")
      ->required();
  sweep->add_flag("--force", options->force, "Run points even when an identical scene has a stored result");
  add_naming_options(*sweep, options->naming,
                     "Name the sweep, unique among the sweeps, to use instead of its id: A-Z a-z 0-9 . _ -",
                     "Label the sweep and each of its jobs, key=value");
  add_output_option(*sweep, options->format);
  sweep->callback([&client, options] { run_sweep(client, *options); });
}

}  // namespace pipeflow::client
