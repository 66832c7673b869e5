// pipeflow sweeps [--name NAME] [--label key=value]...: lists the sweeps.
#include <google/protobuf/util/time_util.h>

#include <iostream>
#include <memory>

#include "commands.h"
#include "connection.h"
#include "job_table.h"
#include "naming.h"
#include "output.h"

namespace pipeflow::client {

namespace {
struct SweepsOptions {
  NamingOptions filter;
  OutputFormat format = OutputFormat::table;
};

void run_sweeps(const ClientOptions& client, const SweepsOptions& options) {
  v1::ListSweepsRequest request;
  request.set_name(options.filter.name);
  set_labels(options.filter.labels, *request.mutable_labels());
  Connection connection(client);
  const std::vector<v1::SweepSummary> sweeps = connection.call_all_pages(
      &v1::Pipeflow::StubInterface::ListSweeps, request, &v1::ListSweepsResponse::mutable_sweeps);
  if (options.format == OutputFormat::json) {
    print_json_array(std::cout, sweeps);
    return;
  }
  Table table{{{"id"}, {"name"}, {"points"}, {"states"}, {"created"}, {"labels"}}, {}};
  for (const v1::SweepSummary& sweep : sweeps)
    table.rows.push_back({sweep.id(), sweep.name(), std::uint64_t{sweep.points()},
                          counts_text(sweep.counts(), /*omit_empty=*/true),
                          google::protobuf::util::TimeUtil::ToString(sweep.created_at()), labels_text(sweep.labels())});
  print_table(std::cout, table, options.format);
}
}  // namespace

void add_sweeps_command(CLI::App& app, const ClientOptions& client) {
  auto options = std::make_shared<SweepsOptions>();
  CLI::App* sweeps = app.add_subcommand("sweeps", "List the sweeps: id, name, points, their jobs' states, created");
  add_naming_options(*sweeps, options->filter, "Only the sweep of this name", "Only sweeps with this label, key=value");
  add_output_option(*sweeps, options->format);
  sweeps->callback([&client, options] { run_sweeps(client, *options); });
}

}  // namespace pipeflow::client
