// pipeflow tradeoff SCENE: what accuracy costs in time. Runs the scene over the seeds at each numerical
// setting of tradeoff::settings() and, per setting, head-on collisions (e at 1 m/s, and the energy
// balance of elastic ones); prints each setting's cost and errors beside the reference, plots the
// frontier and names the cheapest setting within the tolerance. A scene that two settings share (the
// collisions do not depend on the neighbour skin) is submitted once, and the server reuses the stored
// result of an identical scene: running the command again costs only the jobs not yet succeeded.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <iostream>
#include <map>
#include <memory>
#include <thread>

#include "commands.h"
#include "connection.h"
#include "figures.h"
#include "output.h"
#include "result_download.h"
#include "runfile/h5md_format.h"
#include "runfile/run_file.h"
#include "scene/scene_file.h"
#include "tradeoff_study.h"

namespace pipeflow::client {

namespace {
using tradeoff::Compared;
using tradeoff::Comparison;
using tradeoff::Measured;
using tradeoff::Setting;

struct TradeoffOptions {
  std::string scene;
  std::vector<std::string> overrides;
  unsigned seeds = 3;
  double tolerance = 0.02;
  std::string plot;
  OutputFormat format = OutputFormat::table;
};

// The jobs of one setting.
struct SettingJobs {
  Setting setting;
  std::vector<std::string> flow;  // one per seed
  std::string collision, elastic_collision;
};

// Submits each distinct scene once; returns its job's id.
class Submitter {
 public:
  explicit Submitter(Connection& connection) : connection_(connection) {}

  v1::Job submit(const v1::Scene& scene) {
    v1::SubmitRequest request;
    *request.mutable_scene() = scene;
    v1::Job job = connection_.call(&v1::Pipeflow::StubInterface::Submit, request).job();
    submitted_.emplace(scene.SerializeAsString(), job.id());
    return job;
  }
  std::string id(const v1::Scene& scene) {
    const auto it = submitted_.find(scene.SerializeAsString());
    return it != submitted_.end() ? it->second : submit(scene).id();
  }

 private:
  Connection& connection_;
  std::map<std::string, std::string> submitted_;  // by the scene's serialization (one process: stable)
};

bool finished(const v1::Job& job) {
  return job.state() == v1::SUCCEEDED || job.state() == v1::FAILED || job.state() == v1::CANCELLED;
}

// Every job until all have finished, polled each second, with a count on stderr: redrawn on a terminal,
// a line per change in a log.
std::map<std::string, v1::Job> wait_for(Connection& connection, const std::vector<std::string>& ids) {
  std::map<std::string, v1::Job> jobs;
  const bool terminal = isatty(STDERR_FILENO);
  std::string shown;
  for (;;) {
    std::size_t done = 0, running = 0;
    for (const std::string& id : ids) {
      auto it = jobs.find(id);
      if (it == jobs.end() || !finished(it->second)) {
        v1::GetJobRequest request;
        request.set_job_id(id);
        jobs[id] = connection.call(&v1::Pipeflow::StubInterface::GetJob, request);
      }
      done += finished(jobs[id]);
      running += jobs[id].state() == v1::RUNNING;
    }
    const std::string line = formatted("tradeoff: %zu of %zu jobs finished, %zu running", done, ids.size(), running);
    if (line != shown) std::cerr << (terminal ? "\r" + line + "\033[K" : line + "\n") << std::flush;
    shown = line;
    if (done == ids.size()) break;
    std::this_thread::sleep_for(std::chrono::seconds(1));
  }
  if (terminal) std::cerr << '\n';
  return jobs;
}

std::string failure_text(const v1::Job& job) {
  if (job.state() == v1::CANCELLED) return "cancelled";
  return v1::FailureKind_Name(job.failure().kind()) + ": " + job.failure().message();
}

// e of each pair of a collision job, from the velocities of its run file's last snapshot; each job's
// file is fetched once, however many settings share it (the skins share the reference's).
class CollisionResults {
 public:
  explicit CollisionResults(Connection& connection) : connection_(connection) {}

  const std::vector<double>& restitutions(const std::string& job) {
    if (const auto known = restitutions_.find(job); known != restitutions_.end()) return known->second;
    const FetchedResult file(connection_, job);
    const auto velocity = runfile::RunFile(file.path()).read(runfile::snapshot(runfile::kVelocity).value());
    if (velocity.shape.size() != 3 || velocity.shape[0] == 0 || velocity.shape[2] != 3)
      throw ClientError(ExitCode::other, "the collision " + job + " has no velocities of T x N x 3");
    const std::size_t frame = velocity.shape[1] * 3;
    return restitutions_[job] = tradeoff::restitutions(std::span(velocity.values).last(frame));
  }

 private:
  Connection& connection_;
  std::map<std::string, std::vector<double>> restitutions_;
};

Measured measure(CollisionResults& collisions, const SettingJobs& setting, const std::map<std::string, v1::Job>& jobs) {
  Measured m;
  m.setting = setting.setting;
  for (const std::string& id : setting.flow) {
    const v1::Job& job = jobs.at(id);
    if (job.state() == v1::SUCCEEDED) {
      m.runs.push_back(job.summary());
      m.timestep = job.summary().timestep();
    } else if (m.failure.empty()) {
      m.failure = id + " " + failure_text(job);
    }
  }
  for (const auto& [id, restitutions] : {std::pair{setting.collision, &m.restitutions},
                                          std::pair{setting.elastic_collision, &m.elastic_restitutions}}) {
    if (const v1::Job& job = jobs.at(id); job.state() == v1::SUCCEEDED)
      *restitutions = collisions.restitutions(id);
    else if (m.failure.empty())
      m.failure = id + " (collisions) " + failure_text(job);
  }
  return m;
}

Cell optional_cell(std::optional<double> value) { return value ? Cell(*value) : Cell(); }
Cell estimate_cell(const std::optional<v1::Estimate>& e) {
  return e ? Cell(MeanWithError{e->mean(), e->standard_error()}) : Cell();
}

Table comparison_table(const Comparison& comparison) {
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
  for (const Compared& c : comparison.settings) {
    const Measured& m = *c.measured;
    table.rows.push_back({m.setting.name, m.timestep > 0 ? Cell(m.timestep) : Cell(), optional_cell(c.cost),
                          optional_cell(c.restitution), optional_cell(c.restitution_error),
                          optional_cell(c.energy_error), estimate_cell(c.mass_flux), optional_cell(c.mass_flux_error),
                          estimate_cell(c.sigma), optional_cell(c.sigma_error),
                          m.failure.empty() ? Cell() : Cell(m.failure)});
  }
  return table;
}

// Error against cost, one series per measure, with the seed spread and the tolerance as lines.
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
      cheapest = cheapest > 0 ? std::min(cheapest, *c.cost) : *c.cost;
      dearest = std::max(dearest, *c.cost);
    }
  };
  add("restitution at 1 m/s (largest over the pairs)", &Compared::restitution_error);
  add("energy balance (elastic collisions)", &Compared::energy_error);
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

void run_tradeoff(const ClientOptions& client, const TradeoffOptions& options) {
  v1::Scene reference = scene::read_scene_file(options.scene);
  for (const std::string& assignment : options.overrides) scene::apply_override(reference, assignment);
  const std::uint64_t first_seed = reference.has_seed() ? reference.seed() : 1;

  Connection connection(client);
  Submitter submitter(connection);
  // The reference's resolved scene (from its first job) gives the values a setting changes.
  v1::Scene first = reference;
  first.set_seed(first_seed);
  const v1::Job first_job = submitter.submit(first);
  const v1::Scene& resolved = first_job.resolved_scene();
  const double diameter = resolved.particles().diameter();

  std::vector<SettingJobs> plan;
  std::vector<std::string> ids;
  for (const Setting& setting : tradeoff::settings()) {
    SettingJobs jobs{setting, {}, {}, {}};
    const v1::Scene scene = tradeoff::apply(setting, reference, resolved);
    for (unsigned k = 0; k < options.seeds; ++k) {
      v1::Scene seeded = scene;
      seeded.set_seed(first_seed + k);
      jobs.flow.push_back(submitter.id(seeded));
    }
    jobs.collision = submitter.id(tradeoff::head_on_collisions(scene, diameter));
    jobs.elastic_collision = submitter.id(tradeoff::head_on_collisions(scene, diameter, 1.0));
    for (const std::string& id : jobs.flow) ids.push_back(id);
    ids.insert(ids.end(), {jobs.collision, jobs.elastic_collision});
    plan.push_back(std::move(jobs));
  }
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  std::cerr << "tradeoff: " << plan.size() << " settings x " << options.seeds << " seeds and 2 collisions each: "
            << ids.size() << " distinct jobs\n";

  const auto jobs = wait_for(connection, ids);
  std::vector<Measured> measured;
  CollisionResults collisions(connection);
  for (const SettingJobs& setting : plan) measured.push_back(measure(collisions, setting, jobs));
  const Comparison comparison = tradeoff::compare(measured);

  print_table(std::cout, comparison_table(comparison), options.format);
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
      ->check(CLI::PositiveNumber);
  command->add_option("--plot", options->plot, "Write the frontier, error against cost, to STEM.png and STEM.svg");
  add_output_option(*command, options->format);
  command->callback([&client, options] { run_tradeoff(client, *options); });
}

}  // namespace pipeflow::client
