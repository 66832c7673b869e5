// pipeflow study SWEEP: the statistics of a sweep over its seeds, one row per point.
#include <iostream>
#include <memory>

#include "commands.h"
#include "connection.h"
#include "output.h"

namespace pipeflow::client {

namespace {
struct StudyOptions {
  std::string sweep;
  OutputFormat format = OutputFormat::table;
};

Table study_table(const v1::Study& study) {
  Table table;
  for (const std::string& parameter : study.parameters()) table.columns.push_back({parameter});
  table.columns.insert(table.columns.end(), {{"runs"},
                                             {"succeeded"},
                                             {"Q", "Q [kg/s]", true},
                                             {"v_z", "<v_z> [m/s]", true},
                                             {"sigma_mdot0", "σ(ṁ0) [kg/s]", true},
                                             {"jammed_fraction", "jammed"},
                                             {"wall_time", "wall time [s]"}});
  for (const v1::StudyRow& row : study.rows()) {
    std::vector<Cell> cells;
    for (const std::string& parameter : study.parameters()) {
      Cell value;
      for (const v1::AxisValue& point_value : row.point_values())
        if (point_value.path() == parameter) value = point_value.value();
      cells.push_back(value);
    }
    cells.insert(cells.end(), {std::uint64_t{row.runs()}, std::uint64_t{row.succeeded()}});
    if (row.succeeded() == 0) {  // no statistics: leave them blank rather than print zeros
      cells.resize(table.columns.size());
    } else {
      auto estimate = [](const v1::Estimate& e) { return MeanWithError{e.mean(), e.standard_error()}; };
      cells.insert(cells.end(),
                   {estimate(row.mass_flux()), estimate(row.mean_axial_velocity()),
                    estimate(row.mass_flux_z0_sigma()), row.jammed_fraction(), row.wall_time().mean()});
    }
    table.rows.push_back(std::move(cells));
  }
  return table;
}

void run_study(const ClientOptions& client, const StudyOptions& options) {
  v1::GetStudyRequest request;
  request.set_sweep_id(options.sweep);
  Connection connection(client);
  print_table(std::cout, study_table(connection.call(&v1::Pipeflow::StubInterface::GetStudy, request)),
              options.format);
}
}  // namespace

void add_study_command(CLI::App& app, const ClientOptions& client) {
  auto options = std::make_shared<StudyOptions>();
  CLI::App* study = app.add_subcommand(
      "study", "A sweep's results: one row per point of its non-seed axes, mean ± standard error over seeds");
  study->add_option("sweep", options->sweep, "Sweep id, e.g. s3")->required();
  add_output_option(*study, options->format);
  study->callback([&client, options] { run_study(client, *options); });
}

}  // namespace pipeflow::client
