// pipeflow plot JOB|RUN.h5 [-o STEM]: the pictures users look at first, from a job's run file: the
// spatio-temporal diagrams of phi(t, z) and mdot(t, z) (Figs. 1b and 1c) and the kinetic energy over time,
// their colours set by the steady window (figures.h colour_range).
// pipeflow plot SWEEP --fit LAW [-o STEM]: the figures of a fit of the paper's laws to a sweep's study.

#include <filesystem>
#include <iostream>
#include <memory>

#include "commands.h"
#include "connection.h"
#include "errors.h"
#include "figures.h"
#include "naming.h"
#include "result_download.h"
#include "runfile/h5md_format.h"
#include "runfile/run_file.h"
#include "study_fit_option.h"

namespace pipeflow::client {

namespace {
struct PlotOptions {
  std::string source;  // a job id, a run file, or with fit a sweep id
  std::string stem;    // default: the job or sweep id, or the file's name without .h5
  v1::StudyFit fit = v1::NO_FIT;
};

using Paths = std::vector<std::filesystem::path>;

// The statistics' start, from which the colours of the fields are taken.
double settle_time(const runfile::RunFile& run) { return run.read(runfile::derived_value("settle_time")).values.at(0); }

// The run's t x z field `dataset`, with the titles and names that `f` gives it.
Field field(const runfile::RunFile& run, const char* dataset, Field f) {
  const runfile::TimeSeries series = runfile::observable(dataset);
  const auto values = run.read(series.value());
  f.times = run.read(series.time()).values;
  f.values = values.values;
  f.slabs = values.shape.size() == 2 ? values.shape[1] : 0;
  f.length = run.read(runfile::box_edges(runfile::kGrains)).values.at(2);
  f.steady_from = settle_time(run);
  return f;
}

void append(Paths& written, const Paths& files) { written.insert(written.end(), files.begin(), files.end()); }

Paths plot_run(const std::filesystem::path& file, const std::filesystem::path& stem) {
  const runfile::RunFile run(file);
  Paths written;
  Field packing_fraction;
  packing_fraction.title = "packing fraction #gf(t, z)";
  packing_fraction.symbol = "#gf";
  packing_fraction.name = "phi";
  append(written,
         plot_field(field(run, runfile::kPackingFraction, packing_fraction), stem.string() + "-packing_fraction"));
  Field mass_flux;  // downwards positive, negative in a slab whose grains move up
  mass_flux.title = "mass flux #fiṁ#fn(t, z)";
  mass_flux.symbol = "#fiṁ#fn";
  mass_flux.name = "mdot";
  mass_flux.unit = "kg/s";
  mass_flux.is_signed = true;
  append(written, plot_field(field(run, runfile::kSlabMassFlux, mass_flux), stem.string() + "-mass_flux"));
  Series energy;
  const runfile::TimeSeries translational = runfile::observable(runfile::kKineticEnergyTranslational);
  energy.times = run.read(translational.time()).values;
  energy.values = run.read(translational.value()).values;
  const auto rotational = run.read(runfile::observable(runfile::kKineticEnergyRotational).value()).values;
  for (std::size_t i = 0; i < energy.values.size() && i < rotational.size(); ++i) energy.values[i] += rotational[i];
  energy.title = "kinetic energy (translational + rotational)";
  energy.symbol = "E#dkin#u";
  energy.name = "E_kin";
  energy.unit = "J";
  energy.steady_from = settle_time(run);
  append(written, plot_series(energy, stem.string() + "-kinetic_energy"));
  return written;
}

Paths plot_job(const ClientOptions& client, const std::string& job, const std::filesystem::path& stem) {
  Connection connection(client);
  const FetchedResult file(connection, job);
  return plot_run(file.path(), stem);
}

// What tells apart the figures of a fit with several results, in GetStudy's order (service.proto).
std::vector<std::string> figure_names(v1::StudyFit fit) {
  switch (fit) {
    case v1::HELIX:
      return {"flux", "sigma"};
    case v1::JAMMING:
      return {"n_jam", "onset"};
    default:
      return {};
  }
}

// STEM-LAW.png, .svg, .pdf and .csv, or STEM-LAW-NAME.* for each of several results with a figure.
Paths plot_fit(const ClientOptions& client, const std::string& sweep, v1::StudyFit fit, const std::string& stem) {
  Connection connection(client);
  v1::GetStudyRequest request;
  request.set_sweep_id(id_or_sweep_name(connection, sweep));
  request.set_fit(fit);
  const v1::Study study = connection.call(&v1::Pipeflow::StubInterface::GetStudy, request);
  const std::string law = study_fit_name(fit), file_stem = stem + "-" + law;
  const std::vector<std::string> names = figure_names(fit);
  Paths written;
  for (int i = 0; i < study.fits_size(); ++i) {
    if (!study.fits(i).has_figure()) continue;
    const auto index = static_cast<std::size_t>(i);
    append(written, plot_figure(study.fits(i).figure(), index < names.size() ? file_stem + "-" + names[index] : file_stem));
  }
  if (written.empty())
    throw ClientError(ExitCode::bad_input, "the " + law + " fit of " + sweep + " has no figure (`pipeflow study " + sweep +
                                               " --fit " + law + "` prints its table)");
  return written;
}

void run_plot(const ClientOptions& client, const PlotOptions& options) {
  const std::filesystem::path source(options.source);
  const bool run_file = source.extension() == ".h5";
  const std::filesystem::path stem = !options.stem.empty() ? std::filesystem::path(options.stem)
                                     : run_file            ? source.stem()
                                                           : source;
  check_writable_directory(stem);  // before any download or PLplot, which would abort the program
  Paths written;
  if (options.fit != v1::NO_FIT) {
    if (run_file) throw ClientError(ExitCode::bad_input, "--fit takes a sweep id (s3), not a run file");
    written = plot_fit(client, options.source, options.fit, stem.string());
  } else if (run_file) {
    if (!std::filesystem::exists(source)) throw ClientError(ExitCode::bad_input, "no file " + source.string());
    written = plot_run(source, stem);
  } else {
    written = plot_job(client, options.source, stem);
  }
  for (const auto& path : written) std::cout << path.string() << '\n';
}
}  // namespace

void add_plot_command(CLI::App& app, const ClientOptions& client) {
  auto options = std::make_shared<PlotOptions>();
  CLI::App* plot = app.add_subcommand(
      "plot",
      "Figures as PNG, SVG and PDF, each with its data as CSV: of one run (JOB or RUN.h5), phi(t, z), mdot(t, z) "
      "and the kinetic energy over time; of a sweep's fit (SWEEP --fit LAW), its rows beside the fitted law and "
      "the paper's");
  plot->add_option("source", options->source, "A job id (j42), a run file RUN.h5 on this machine, or with --fit a sweep id (s3) or name")
      ->required();
  plot->add_option("-o,--output", options->stem,
                   "Stem of the files: STEM-packing_fraction.png, .svg, .pdf and .csv, ..., or with --fit STEM-LAW.png, "
                   "STEM-helix-flux.png, ... (default: the job or sweep id, or the file name)");
  add_study_fit_option(*plot, options->fit,
                       "Plot this fit of the sweep's rows: beverloo (Q0 against D), helix (Q/Q0 and sigma/sigma0 "
                       "against 1/lambda or x), helix-beverloo (Q against D, eqn 11), jamming (n_jam(t) per row, "
                       "t0 against Vf), lognormal (f(mdot0) per row)");
  plot->callback([&client, options] { run_plot(client, *options); });
}

}  // namespace pipeflow::client
