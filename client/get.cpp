// pipeflow get JOB -o FILE.h5: downloads a job's HDF5 run file and writes FILE.xdmf2 beside it for
// ParaView. The worker cannot: it knows the file only under its own temporary name.
#include <iostream>
#include <memory>

#include "commands.h"
#include "connection.h"
#include "result_download.h"
#include "runfile/xdmf_writer.h"

namespace pipeflow::client {

namespace {
struct GetOptions {
  std::string job;
  std::string output;
};

void run_get(const ClientOptions& client, const GetOptions& options) {
  Connection connection(client);
  const std::uint64_t written = download_result(connection, options.job, options.output);
  std::cerr << "wrote " << written << " bytes to " << options.output << '\n';
  if (const auto xdmf = runfile::write_xdmf_beside(options.output, std::cerr))
    std::cerr << "for ParaView: " << xdmf->string() << '\n';
}
}  // namespace

void add_get_command(CLI::App& app, const ClientOptions& client) {
  auto options = std::make_shared<GetOptions>();
  CLI::App* get =
      app.add_subcommand("get", "Download a job's HDF5 run file, with an XDMF file beside it for ParaView");
  get->add_option("job", options->job, "Job id, e.g. j42")->required();
  get->add_option("-o,--output", options->output, "The file to write, e.g. run.h5 (replaced if it exists)")
      ->required();
  get->callback([&client, options] { run_get(client, *options); });
}

}  // namespace pipeflow::client
