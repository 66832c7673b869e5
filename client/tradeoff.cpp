// pipeflow tradeoff SCENE: what accuracy costs in time. The engine (the settings, their jobs and the
// comparison) is the library pipeflow_tradeoff in client/tradeoff/; this command reads the scene, shows
// how far the jobs are, and prints each setting's cost and errors beside the reference, the frontier
// and the cheapest setting within the tolerance.
#include <unistd.h>

#include <algorithm>
#include <iostream>
#include <memory>

#include "commands.h"
#include "common/command_line.h"
#include "connection.h"
#include "figures.h"
#include "output.h"
#include "pipeflow/v1/tradeoff.pb.h"
#include "scene/scene_file.h"
#include "tradeoff_run.h"

namespace pipeflow::client {

namespace {
using tradeoff::Compared;
using tradeoff::Comparison;
using tradeoff::Measured;

struct TradeoffOptions {
  std::string scene;
  std::vector<std::string> overrides;
  unsigned seeds = 3;
  double tolerance = 0.02;
  std::string plot;
  OutputFormat format = OutputFormat::table;
};

// The comparison as the contract's message: what -o json prints, and what the table shows.
v1::Tradeoff to_message(const Comparison& comparison, double tolerance) {
  v1::Tradeoff message;
  for (const Compared& c : comparison.settings) {
    const Measured& m = *c.measured;
    v1::TradeoffSetting& row = *message.add_settings();
    row.set_setting(m.setting.name);
    row.set_timestep(m.timestep);
    if (c.cost) row.set_cost(*c.cost);
    if (c.restitution) row.set_restitution(*c.restitution);
    if (c.restitution_error) row.set_restitution_error(*c.restitution_error);
    if (c.energy_error) row.set_energy_error(*c.energy_error);
    if (c.mass_flux) *row.mutable_mass_flux() = *c.mass_flux;
    if (c.mass_flux_error) row.set_mass_flux_error(*c.mass_flux_error);
    if (c.sigma) *row.mutable_sigma_mdot0() = *c.sigma;
    if (c.sigma_error) row.set_sigma_error(*c.sigma_error);
    row.set_failure(m.failure);
  }
  if (comparison.mass_flux_spread) message.set_mass_flux_spread(*comparison.mass_flux_spread);
  if (comparison.sigma_spread) message.set_sigma_spread(*comparison.sigma_spread);
  message.set_tolerance(tolerance);
  if (const Compared* cheapest = tradeoff::cheapest_within(comparison, tolerance))
    message.set_cheapest(cheapest->measured->setting.name);
  return message;
}

Table comparison_table(const v1::Tradeoff& tradeoff) {
  Table table;
  table.columns = {{"setting"},
                   {"timestep", "dt [s]"},
                   {"cost", "wall s per sim. s"},
                   {"restitution", "e(1 m/s)"},
                   {"restitution_error", "e error"},
                   {"energy_error", "energy error"},
                   {"Q", "Q [kg/s]", true},
                   {"Q_error", "Q error"},
                   {"sigma_mdot0", "σ(ṁ0) [kg/s]", true},
                   {"sigma_error", "σ error"},
                   {"failure"}};
  const auto optional_cell = [](bool has, double value) { return has ? Cell(value) : Cell(); };
  const auto estimate_cell = [](bool has, const v1::Estimate& e) {
    return has ? Cell(MeanWithError{e.mean(), e.standard_error()}) : Cell();
  };
  for (const v1::TradeoffSetting& s : tradeoff.settings())
    table.rows.push_back({s.setting(), optional_cell(s.timestep() > 0, s.timestep()),
                          optional_cell(s.has_cost(), s.cost()), optional_cell(s.has_restitution(), s.restitution()),
                          optional_cell(s.has_restitution_error(), s.restitution_error()),
                          optional_cell(s.has_energy_error(), s.energy_error()),
                          estimate_cell(s.has_mass_flux(), s.mass_flux()),
                          optional_cell(s.has_mass_flux_error(), s.mass_flux_error()),
                          estimate_cell(s.has_sigma_mdot0(), s.sigma_mdot0()),
                          optional_cell(s.has_sigma_error(), s.sigma_error()),
                          s.failure().empty() ? Cell() : Cell(s.failure())});
  return table;
}

// Error against cost, one series per measure, each point named by its setting, with the seed spread and
// the tolerance as lines.
v1::Figure frontier(const Comparison& comparison, double tolerance) {
  v1::Figure figure;
  figure.set_title("what accuracy costs: each point a numerical setting");
  figure.set_x_axis("wall-clock s per simulated s");
  figure.set_y_axis("relative error against the reference");
  figure.set_log_x(true);
  figure.set_log_y(true);
  double cheapest = 0, dearest = 0;
  const auto add = [&](const std::string& label, std::optional<double> Compared::*error) {
    v1::FigureSeries& series = *figure.add_series();
    series.set_label(label);
    for (const Compared& c : comparison.settings) {
      if (!c.cost || !(c.*error)) continue;
      series.add_x(*c.cost);
      series.add_y(*(c.*error));
      series.add_point_labels(c.measured->setting.name);
      cheapest = cheapest > 0 ? std::min(cheapest, *c.cost) : *c.cost;
      dearest = std::max(dearest, *c.cost);
    }
  };
  add("restitution at 1 m/s", &Compared::restitution_error);  // the largest error over the pairs
  add("energy, elastic collisions", &Compared::energy_error);
  add("Q", &Compared::mass_flux_error);
  add("σ(ṁ0)", &Compared::sigma_error);
  const auto line = [&](const std::string& label, double level) {
    v1::FigureSeries& series = *figure.add_series();
    series.set_label(label);
    series.set_curve(true);
    for (const double x : {cheapest, dearest}) {
      series.add_x(x);
      series.add_y(level);
    }
  };
  if (comparison.mass_flux_spread && *comparison.mass_flux_spread > 0)
    line("seed spread of Q (s.e.)", *comparison.mass_flux_spread);
  line("tolerance", tolerance);
  return figure;
}

void print_conclusion(std::ostream& out, const Comparison& comparison, double tolerance, unsigned seeds) {
  if (comparison.mass_flux_spread && comparison.sigma_spread)
    out << formatted("The reference's seed-to-seed spread (standard error over %u seeds): Q %.2g, σ(ṁ0) %.2g; "
                     "errors in Q and σ below it are not resolved.\n",
                     seeds, *comparison.mass_flux_spread, *comparison.sigma_spread);
  out << "Single precision: not offered, the core computes in double precision only.\n";
  const Compared* cheapest = tradeoff::cheapest_within(comparison, tolerance);
  if (!cheapest) {
    out << formatted("No setting has every error within %.3g.\n", tolerance);
    return;
  }
  const Compared& reference = comparison.settings.front();
  out << formatted("Cheapest within %.3g: %s, %.3g wall s per simulated s", tolerance,
                   cheapest->measured->setting.name.c_str(), *cheapest->cost);
  if (reference.cost) out << formatted(" (%.2f x the reference's cost)", *cheapest->cost / *reference.cost);
  out << ".\n";
  if (comparison.mass_flux_spread && *comparison.mass_flux_spread > tolerance)
    out << "The seed spread of Q exceeds the tolerance: run more seeds (--seeds) to tell the settings apart.\n";
}

// The plan once, then the count of finished jobs whenever it changes: redrawn on a terminal, a line per
// change in a log.
class ProgressLine {
 public:
  explicit ProgressLine(unsigned seeds) : seeds_(seeds), terminal_(isatty(STDERR_FILENO)) {}
  ~ProgressLine() {
    if (terminal_ && !shown_.empty()) std::cerr << '\n';
  }

  void show(const tradeoff::Progress& p) {
    if (shown_.empty())
      std::cerr << "tradeoff: " << p.settings << " settings x " << seeds_ << " seeds and 2 collisions each: " << p.jobs
                << " distinct jobs\n";
    const std::string line = formatted("tradeoff: %zu of %zu jobs finished, %zu running", p.finished, p.jobs, p.running);
    if (line != shown_) std::cerr << (terminal_ ? "\r" + line + "\033[K" : line + "\n") << std::flush;
    shown_ = line;
  }

 private:
  unsigned seeds_;
  bool terminal_;
  std::string shown_;
};

void run_tradeoff(const ClientOptions& client, const TradeoffOptions& options) {
  if (!options.plot.empty()) check_writable_directory(options.plot);  // before the jobs, not after them
  v1::Scene reference = scene::read_scene_file(options.scene);
  for (const std::string& note : scene::apply_overrides(reference, options.overrides))
    std::cerr << "pipeflow: " << note << '\n';
  Connection connection(client);
  std::vector<Measured> measured;
  {
    ProgressLine progress(options.seeds);
    measured = tradeoff::run_settings(connection, reference, options.seeds,
                                      [&](const tradeoff::Progress& p) { progress.show(p); });
  }
  const Comparison comparison = tradeoff::compare(measured);

  const v1::Tradeoff message = to_message(comparison, options.tolerance);
  if (options.format == OutputFormat::json)
    print_json(std::cout, message);
  else
    print_table(std::cout, comparison_table(message), options.format);
  print_conclusion(options.format == OutputFormat::table ? std::cout : std::cerr, comparison, options.tolerance,
                   options.seeds);
  if (!options.plot.empty())
    for (const auto& path : plot_figure(frontier(comparison, options.tolerance), options.plot))
      std::cerr << "wrote " << path.string() << '\n';
}
}  // namespace

void add_tradeoff_command(CLI::App& app, const ClientOptions& client) {
  auto options = std::make_shared<TradeoffOptions>();
  CLI::App* command = app.add_subcommand(
      "tradeoff",
      "What accuracy costs: runs the scene at coarser and finer timesteps, a softened material and other "
      "neighbour skins, and compares cost and errors with the scene as given");
  command->add_option("scene", options->scene, "Scene file: protobuf text format or JSON")->required();
  command->add_option("--set", options->overrides, "Override a field of the scene: path=value (repeatable)")
      ->allow_extra_args(false);
  command->add_option("--seeds", options->seeds, "Seeds per setting, from the scene's seed on")
      ->default_val(3)
      ->check(CLI::Range(1, 100));
  command->add_option("--tolerance", options->tolerance, "Largest relative error the cheapest setting may have")
      ->default_val(0.02)
      ->check(pipeflow::kPositiveNumber);
  command->add_option("--plot", options->plot, "Write the frontier, error against cost, to STEM.png, .svg and .pdf, its points to STEM.csv");
  add_output_option(*command, options->format);
  command->callback([&client, options] { run_tradeoff(client, *options); });
}

}  // namespace pipeflow::client
