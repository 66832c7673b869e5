// pipeflow jobs [--sweep SWEEP] [--state STATE] [--name NAME] [--label key=value]...: lists jobs.
#include <iostream>
#include <memory>

#include "cli_choice.h"
#include "commands.h"
#include "connection.h"
#include "job_table.h"
#include "naming.h"
#include "output.h"

namespace pipeflow::client {

namespace {
struct JobsOptions {
  std::string sweep;
  v1::JobState state = v1::JOB_STATE_UNSPECIFIED;  // any
  NamingOptions filter;
  OutputFormat format = OutputFormat::table;
};

void run_jobs(const ClientOptions& client, const JobsOptions& options) {
  Connection connection(client);
  v1::ListJobsRequest request;
  if (!options.sweep.empty()) request.set_sweep_id(id_or_sweep_name(connection, options.sweep));
  request.set_state(options.state);
  request.set_name(options.filter.name);
  set_labels(options.filter.labels, *request.mutable_labels());
  print_jobs(std::cout, list_jobs(connection, request), options.format);
}
}  // namespace

void add_jobs_command(CLI::App& app, const ClientOptions& client) {
  auto options = std::make_shared<JobsOptions>();
  CLI::App* jobs = app.add_subcommand("jobs", "List jobs, all or those of a sweep or in a state");
  jobs->add_option("--sweep", options->sweep, "Only this sweep's jobs (its id or name)");
  add_choice_option(*jobs, "--state", named_states(), options->state, "Only jobs in this state");
  add_naming_options(*jobs, options->filter, "Only jobs of this name", "Only jobs with this label, key=value");
  add_output_option(*jobs, options->format);
  jobs->callback([&client, options] { run_jobs(client, *options); });
}

}  // namespace pipeflow::client
