// pipeflow delete JOB... | --sweep SWEEP [--force]: removes jobs, or a sweep with its jobs, and their files.
#include <iostream>
#include <memory>

#include "commands.h"
#include "connection.h"
#include "errors.h"
#include "naming.h"
#include "output.h"

namespace pipeflow::client {

namespace {
struct DeleteOptions {
  std::vector<std::string> jobs;
  std::string sweep;
  bool force = false;
  OutputFormat format = OutputFormat::table;
};

void run_delete(const ClientOptions& client, const DeleteOptions& options) {
  if (options.jobs.empty() == options.sweep.empty())
    throw ClientError(ExitCode::bad_input, "delete takes job ids or --sweep SWEEP, one of the two");
  Connection connection(client);
  std::vector<std::string> ids = options.jobs;
  if (!options.sweep.empty()) ids = {id_or_sweep_name(connection, options.sweep)};
  // One call per id, in order; the first refusal stops the rest (those before it are deleted).
  std::vector<v1::DeleteResponse> responses;
  for (const std::string& id : ids) {
    v1::DeleteRequest request;
    request.set_id(id);
    request.set_force(options.force);
    responses.push_back(connection.call(&v1::Pipeflow::StubInterface::Delete, request));
  }
  if (options.format == OutputFormat::json) return print_json_array(std::cout, responses);
  Table table{{{"id"}, {"jobs"}, {"files"}}, {}};
  for (const v1::DeleteResponse& response : responses)
    table.rows.push_back({response.id(), std::uint64_t{response.jobs()}, std::uint64_t{response.files()}});
  print_table(std::cout, table, options.format);
}
}  // namespace

void add_delete_command(CLI::App& app, const ClientOptions& client) {
  auto options = std::make_shared<DeleteOptions>();
  CLI::App* erase = app.add_subcommand(
      "delete", "Delete finished jobs, or a sweep with all its jobs, and the files only they name");
  erase->add_option("jobs", options->jobs, "Job ids, e.g. j42 (a sweep's job goes only with its sweep)");
  erase->add_option("--sweep", options->sweep, "A sweep, by id (s3) or name, with all its jobs");
  erase->add_flag("--force", options->force, "Cancel queued and running jobs first instead of refusing them");
  add_output_option(*erase, options->format);
  erase->callback([&client, options] { run_delete(client, *options); });
}

}  // namespace pipeflow::client
