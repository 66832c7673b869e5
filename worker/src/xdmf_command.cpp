#include "xdmf_command.h"

#include <iostream>
#include <memory>

#include "runfile/xdmf_writer.h"

namespace pipeflow::worker {

void add_xdmf_command(CLI::App& app) {
  auto run_files = std::make_shared<std::vector<std::string>>();
  CLI::App* xdmf = app.add_subcommand(
      "xdmf", "Write NAME.xdmf2 beside each run file NAME.h5, for ParaView (run and get write it themselves)");
  xdmf->add_option("run_files", *run_files, "HDF5 run files")->required()->check(CLI::ExistingFile);
  xdmf->callback([run_files] {
    for (const std::string& run_file : *run_files) std::cout << runfile::write_xdmf(run_file).string() << '\n';
  });
}

}  // namespace pipeflow::worker
