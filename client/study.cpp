// pipeflow study SWEEP: the statistics of a sweep over its seeds, one row per point.
#include <iostream>
#include <memory>

#include "commands.h"
#include "connection.h"
#include "naming.h"
#include "output.h"
#include "study_fit_option.h"
#include "study_output.h"

namespace pipeflow::client {

namespace {
struct StudyOptions {
  std::string sweep;
  OutputFormat format = OutputFormat::table;
  v1::StudyFit fit = v1::NO_FIT;
};

void run_study(const ClientOptions& client, const StudyOptions& options) {
  v1::GetStudyRequest request;
  Connection connection(client);
  request.set_sweep_id(id_or_sweep_name(connection, options.sweep));
  request.set_fit(options.fit);
  const v1::Study study = connection.call(&v1::Pipeflow::StubInterface::GetStudy, request);
  print_study(std::cout, std::cerr, study, options.fit != v1::NO_FIT, options.format);
}
}  // namespace

void add_study_command(CLI::App& app, const ClientOptions& client) {
  auto options = std::make_shared<StudyOptions>();
  CLI::App* study = app.add_subcommand(
      "study", "A sweep's results: one row per point of its non-seed axes, mean ± standard error over seeds");
  study->add_option("sweep", options->sweep, "Sweep id, e.g. s3, or name")->required();
  add_output_option(*study, options->format);
  add_study_fit_option(*study, options->fit,
                       "Fit a law of the paper to the rows, beside its values: beverloo (Q0 over D), "
                       "helix (Q/Q0 and sigma/sigma0 over x), helix-beverloo (eqn 11), jamming (t0, tau, a0), "
                       "lognormal (f(mdot0) per row), textures (beside Fig. 13's values, of Df 2.5, Vf 0.15)");
  study->callback([&client, options] { run_study(client, *options); });
}

}  // namespace pipeflow::client
