// pipeflow jobs [--sweep ID] [--state STATE]: lists jobs.
#include <iostream>
#include <memory>

#include "cli_choice.h"
#include "commands.h"
#include "connection.h"
#include "job_table.h"
#include "output.h"

namespace pipeflow::client {

namespace {
struct JobsOptions {
  std::string sweep;
  v1::JobState state = v1::JOB_STATE_UNSPECIFIED;  // any
  OutputFormat format = OutputFormat::table;
};

void run_jobs(const ClientOptions& client, const JobsOptions& options) {
  v1::ListJobsRequest request;
  request.set_sweep_id(options.sweep);
  request.set_state(options.state);
  Connection connection(client);
  print_jobs(std::cout, list_jobs(connection, request), options.format);
}
}  // namespace

void add_jobs_command(CLI::App& app, const ClientOptions& client) {
  auto options = std::make_shared<JobsOptions>();
  CLI::App* jobs = app.add_subcommand("jobs", "List jobs, all or those of a sweep or in a state");
  jobs->add_option("--sweep", options->sweep, "Only this sweep's jobs");
  add_choice_option(*jobs, "--state", named_states(), options->state, "Only jobs in this state");
  add_output_option(*jobs, options->format);
  jobs->callback([&client, options] { run_jobs(client, *options); });
}

}  // namespace pipeflow::client
