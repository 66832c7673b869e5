// pipeflow plot JOB|RUN.h5 [-o STEM]: the pictures users look at first, from a job's run file: the
// spatio-temporal diagrams of phi(t, z) and mdot(t, z) (Figs. 1b and 1c) and the kinetic energy over time.
#include <unistd.h>

#include <filesystem>
#include <iostream>
#include <memory>

#include "commands.h"
#include "connection.h"
#include "errors.h"
#include "figures.h"
#include "result_download.h"
#include "run_file.h"

namespace pipeflow::client {

namespace {
struct PlotOptions {
  std::string source;  // a job id or a run file
  std::string stem;    // default: the job id or the file's name without .h5
};

Field field(const worker::RunFile& run, const std::string& name, const std::string& title, const std::string& unit) {
  const auto values = run.read("observables/" + name + "/value");
  Field f;
  f.times = run.read("observables/" + name + "/time").values;
  f.values = values.values;
  f.slabs = values.shape.size() == 2 ? values.shape[1] : 0;
  f.length = run.read("particles/grains/box/edges").values.at(2);
  f.title = title;
  f.unit = unit;
  return f;
}

void plot_run(const std::filesystem::path& file, const std::filesystem::path& stem) {
  const worker::RunFile run(file);
  std::vector<std::filesystem::path> written;
  const auto add = [&](std::vector<std::filesystem::path> files) { written.insert(written.end(), files.begin(), files.end()); };
  add(plot_field(field(run, "packing_fraction", "packing fraction #gf(t, z)", "#gf"),
                 stem.string() + "-packing_fraction"));
  add(plot_field(field(run, "slab_mass_flux", "mass flux #fiṁ#fn(t, z)", "kg/s"), stem.string() + "-mass_flux"));
  Series energy;
  energy.times = run.read("observables/kinetic_energy_translational/time").values;
  energy.values = run.read("observables/kinetic_energy_translational/value").values;
  const auto rotational = run.read("observables/kinetic_energy_rotational/value").values;
  for (std::size_t i = 0; i < energy.values.size() && i < rotational.size(); ++i) energy.values[i] += rotational[i];
  energy.title = "kinetic energy (translational + rotational)";
  energy.axis = "E#dkin#u [J]";
  add(plot_series(energy, stem.string() + "-kinetic_energy"));
  for (const auto& path : written) std::cout << path.string() << '\n';
}

void run_plot(const ClientOptions& client, const PlotOptions& options) {
  const std::filesystem::path source(options.source);
  if (source.extension() == ".h5") {
    if (!std::filesystem::exists(source)) throw ClientError(ExitCode::bad_input, "no file " + source.string());
    plot_run(source, options.stem.empty() ? source.stem() : std::filesystem::path(options.stem));
    return;
  }
  // A job: its file is fetched into a temporary one, removed afterwards.
  const std::filesystem::path temporary =
      std::filesystem::temp_directory_path() / ("pipeflow-plot-" + std::to_string(getpid()) + ".h5");
  struct Remove {
    std::filesystem::path path;
    ~Remove() {
      std::error_code ignored;
      std::filesystem::remove(path, ignored);
    }
  } remove{temporary};
  Connection connection(client);
  download_result(connection, options.source, temporary);
  plot_run(temporary, options.stem.empty() ? std::filesystem::path(options.source) : std::filesystem::path(options.stem));
}
}  // namespace

void add_plot_command(CLI::App& app, const ClientOptions& client) {
  auto options = std::make_shared<PlotOptions>();
  CLI::App* plot = app.add_subcommand(
      "plot", "Figures of one run as PNG and SVG: phi(t, z), mdot(t, z) and the kinetic energy over time");
  plot->add_option("source", options->source, "A job id (j42), or a run file RUN.h5 on this machine")->required();
  plot->add_option("-o,--output", options->stem,
                   "Stem of the files: STEM-packing_fraction.png and .svg, ... (default: the job id or file name)");
  plot->callback([&client, options] { run_plot(client, *options); });
}

}  // namespace pipeflow::client
