// pipeflow study SWEEP: the statistics of a sweep over its seeds, one row per point.
#include <iostream>
#include <memory>

#include "commands.h"
#include "connection.h"
#include "naming.h"
#include "output.h"
#include "study_fit_option.h"

namespace pipeflow::client {

namespace {
struct StudyOptions {
  std::string sweep;
  OutputFormat format = OutputFormat::table;
  v1::StudyFit fit = v1::NO_FIT;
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

// One row per fitted parameter, then the fit's R², each beside the paper's value.
Table fits_table(const v1::Study& study) {
  Table table;
  table.columns = {{"law"}, {"parameter"}, {"value", "value", true}, {"paper"}};
  for (const v1::FitResult& fit : study.fits()) {
    for (const v1::FittedParameter& p : fit.parameters())
      table.rows.push_back({fit.law(), p.name(), MeanWithError{p.value(), p.standard_error()},
                            p.has_paper() ? Cell(p.paper()) : Cell()});
    if (fit.has_r_squared())
      table.rows.push_back({fit.law(), "R^2 over " + std::to_string(fit.points()) + " rows",
                            fit.r_squared(),
                            fit.has_paper_r_squared() ? Cell(fit.paper_r_squared()) : Cell()});
  }
  return table;
}

void run_study(const ClientOptions& client, const StudyOptions& options) {
  v1::GetStudyRequest request;
  Connection connection(client);
  request.set_sweep_id(id_or_sweep_name(connection, options.sweep));
  request.set_fit(options.fit);
  const v1::Study study = connection.call(&v1::Pipeflow::StubInterface::GetStudy, request);
  // With a fit, the machine-readable formats carry the fit alone; a table shows both.
  if (options.fit == v1::NO_FIT || options.format == OutputFormat::table)
    print_table(std::cout, study_table(study), options.format);
  for (int i = 0; i < study.rows_size(); ++i)
    if (!study.rows(i).problem().empty())
      std::cerr << options.sweep << " row " << i + 1 << ": " << study.rows(i).problem() << '\n';
  if (options.fit == v1::NO_FIT) return;
  if (options.format == OutputFormat::table) std::cout << '\n';
  print_table(std::cout, fits_table(study), options.format);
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
                       "lognormal (f(mdot0) per row), textures (Fig. 13)");
  study->callback([&client, options] { run_study(client, *options); });
}

}  // namespace pipeflow::client
