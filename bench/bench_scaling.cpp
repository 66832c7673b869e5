// How the DEM core's cost grows with the number of spheres, single thread, through its own API: the
// benchmark scene (bench/bench_scene.h: d = 1.2 mm, Vf = 0.15, smooth wall, dt = 6e-7 s) in
// two series of N = 1e3 .. 1e6 spheres (N = 1.5 Vf Df^2 L / d):
//   long: Df = 3.5, L growing with N (1e6 spheres: L = 435 m);
//   wide: L = 0.54 m, Df growing with N (1e6 spheres: Df = 99).
//
//   pipeflow_bench_scaling [--series long,wide] [--sizes 1e3,1e4,1e5,1e6] [--repeat 3] [--csv FILE]
//                          [--plot STEM]
//
// Times are CPU time of the process. Each case runs in a child process of its own, so that its memory
// is measured from a clean heap: the resident memory the construction and the run add, per sphere, and
// the peak. Set-up is the construction of the Simulation (the random placement, the first neighbour
// build and force evaluation); the placement alone is timed beside it. The spheres start with radial velocities up to
// --radial-speed (0.5 m/s by default rather than the paper's 0.01 m/s), so that the neighbour list is
// rebuilt within the few hundred steps that a million spheres allow; the run is then a dilute
// granular gas starting to fall, the same state at every N, not the steady flow.
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <malloc.h>
#include <sstream>
#include <string>
#include <vector>

#include "bench_scene.h"
#include "bench_timing.h"
#include "dem/placement.h"
#include "dem/simulation.h"
#include "figures.h"

namespace {

namespace dem = pipeflow::dem;

using pipeflow::bench::kDiameter;
constexpr double kLongPipeDiameter = 3.5;  // in sphere diameters
constexpr double kWidePipeLength = 0.54;   // m

struct Case {
  std::string series;
  double target = 0;  // spheres asked for
  double pipe_diameter = 0;  // in sphere diameters
  double length = 0;  // m
};

// N = 1.5 Vf Df^2 L / d, solved for L (long) or Df (wide).
Case make_case(const std::string& series, double spheres) {
  Case c{series, spheres, kLongPipeDiameter, 0};
  if (series == "long") {
    c.length = spheres / pipeflow::bench::spheres_for(c.pipe_diameter, 1.0);
  } else {
    c.length = kWidePipeLength;
    c.pipe_diameter = std::sqrt(spheres / pipeflow::bench::spheres_for(1.0, c.length));
  }
  return c;
}

dem::SceneSpec scene_of(const Case& c, double radial_speed) {
  dem::SceneSpec s = pipeflow::bench::benchmark_scene(c.pipe_diameter, c.length);
  s.radial_speed = radial_speed;
  return s;
}

struct Result {
  std::string series;
  double pipe_diameter = 0, length = 0;
  std::size_t spheres = 0;
  double placement_s = 0, setup_s = 0;
  double bytes_per_sphere = 0, peak_bytes_per_sphere = 0;  // resident after the run; peak
  std::int64_t steps = 0, rebuilds = 0;
  double ns_per_particle_step = 0;
};

// Resident and peak resident memory of this process, bytes.
struct Memory {
  double resident = 0, peak = 0;
};
Memory memory() {
  std::ifstream status("/proc/self/status");
  Memory m;
  for (std::string line; std::getline(status, line);) {
    std::istringstream fields(line);
    std::string key;
    double kib = 0;
    fields >> key >> kib;
    if (key == "VmRSS:") m.resident = 1024 * kib;
    if (key == "VmHWM:") m.peak = 1024 * kib;
  }
  return m;
}

// Starts the peak resident memory again from the current one (Linux >= 4.0).
void reset_peak() { std::ofstream("/proc/self/clear_refs") << "5"; }

using pipeflow::bench::cpu_seconds;
using pipeflow::bench::median;

struct Budget {
  double particle_steps;
  std::int64_t min_steps, max_steps, warmup;
};

Result run_case(const Case& c, const Budget& budget, double radial_speed) {
  const dem::SceneSpec scene = scene_of(c, radial_speed);
  const dem::Derived derived = dem::derive(scene);
  Result r{c.series, c.pipe_diameter, c.length, scene.count};
  {
    const double start = cpu_seconds();
    dem::place_randomly(scene.count, derived.particle_radius, derived.startup_wall, scene.pipe_length,
                        scene.radial_speed, scene.seed);
    r.placement_s = cpu_seconds() - start;
  }
  malloc_trim(0);
  reset_peak();
  const Memory before = memory();
  const double start = cpu_seconds();
  dem::Simulation sim(scene, derived);
  r.setup_s = cpu_seconds() - start;

  sim.advance(budget.warmup);
  r.steps = std::clamp(static_cast<std::int64_t>(budget.particle_steps / static_cast<double>(sim.size())),
                       budget.min_steps, budget.max_steps);
  const std::int64_t rebuilds_before = sim.neighbor_rebuilds();
  const double timed = cpu_seconds();
  sim.advance(r.steps);
  const double elapsed = cpu_seconds() - timed;
  r.rebuilds = sim.neighbor_rebuilds() - rebuilds_before;
  r.ns_per_particle_step = 1e9 * elapsed / (static_cast<double>(r.steps) * static_cast<double>(sim.size()));

  const Memory after = memory();
  r.bytes_per_sphere = (after.resident - before.resident) / static_cast<double>(sim.size());
  r.peak_bytes_per_sphere = (after.peak - before.resident) / static_cast<double>(sim.size());
  return r;
}

std::string csv_header() {
  return "series,Df,L_m,spheres,placement_s,setup_s,bytes_per_sphere,peak_bytes_per_sphere,steps,rebuilds,"
         "ns_per_particle_step";
}
std::string csv_row(const Result& r) {
  char line[512];
  std::snprintf(line, sizeof line, "%s,%.4g,%.6g,%zu,%.6g,%.6g,%.1f,%.1f,%lld,%lld,%.4g", r.series.c_str(),
                r.pipe_diameter, r.length, r.spheres, r.placement_s, r.setup_s, r.bytes_per_sphere,
                r.peak_bytes_per_sphere, static_cast<long long>(r.steps), static_cast<long long>(r.rebuilds),
                r.ns_per_particle_step);
  return line;
}
Result parse_row(const std::string& line) {
  Result r;
  std::istringstream in(line);
  std::string field;
  std::vector<std::string> f;
  while (std::getline(in, field, ',')) f.push_back(field);
  if (f.size() != 11) throw std::runtime_error("a case's child returned '" + line + "'");
  r.series = f[0];
  r.pipe_diameter = std::stod(f[1]);
  r.length = std::stod(f[2]);
  r.spheres = std::stoul(f[3]);
  r.placement_s = std::stod(f[4]);
  r.setup_s = std::stod(f[5]);
  r.bytes_per_sphere = std::stod(f[6]);
  r.peak_bytes_per_sphere = std::stod(f[7]);
  r.steps = std::stoll(f[8]);
  r.rebuilds = std::stoll(f[9]);
  r.ns_per_particle_step = std::stod(f[10]);
  return r;
}

// Runs the case in a child process, which hands back its CSV row through a pipe.
Result run_in_child(const Case& c, const Budget& budget, double radial_speed) {
  int fds[2];
  if (pipe(fds) != 0) throw std::runtime_error("pipe() failed");
  const pid_t child = fork();
  if (child < 0) throw std::runtime_error("fork() failed");
  if (child == 0) {
    close(fds[0]);
    int status = 0;
    try {
      const std::string row = csv_row(run_case(c, budget, radial_speed)) + "\n";
      if (write(fds[1], row.data(), row.size()) != static_cast<ssize_t>(row.size())) status = 1;
    } catch (const std::exception& e) {
      std::cerr << c.series << " " << c.target << ": " << e.what() << "\n";
      status = 1;
    }
    _exit(status);
  }
  close(fds[1]);
  std::string row;
  char buffer[512];
  for (ssize_t got; (got = read(fds[0], buffer, sizeof buffer)) > 0;) row.append(buffer, static_cast<std::size_t>(got));
  close(fds[0]);
  int status = 0;
  waitpid(child, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || row.empty())
    throw std::runtime_error("the case " + c.series + " N = " + std::to_string(c.target) + " failed");
  row.pop_back();
  return parse_row(row);
}

// The case run `repeat` times, each figure the median of the runs (steps and rebuilds do not vary).
Result median_of_runs(const Case& c, const Budget& budget, double radial_speed, int repeat) {
  std::vector<Result> runs;
  for (int k = 0; k < repeat; ++k) runs.push_back(run_in_child(c, budget, radial_speed));
  Result r = runs.front();
  auto median_by = [&](double Result::*field) {
    std::vector<double> values;
    for (const Result& run : runs) values.push_back(run.*field);
    r.*field = median(values);
  };
  for (double Result::*field : {&Result::placement_s, &Result::setup_s, &Result::bytes_per_sphere,
                                &Result::peak_bytes_per_sphere, &Result::ns_per_particle_step})
    median_by(field);
  return r;
}

void print_header() {
  std::printf("%-11s %7s %10s %9s %11s %10s %11s %11s %7s %9s %11s\n", "series", "Df", "L [m]", "spheres",
              "placement", "set-up", "B/sphere", "peak B/sph", "steps", "steps/reb", "ns/p-step");
}

void print_rows(const std::vector<Result>& results) {
  for (const Result& r : results) {
    char per_rebuild[32];
    if (r.rebuilds > 0)
      std::snprintf(per_rebuild, sizeof per_rebuild, "%.0f", static_cast<double>(r.steps) / static_cast<double>(r.rebuilds));
    else
      std::snprintf(per_rebuild, sizeof per_rebuild, ">%lld", static_cast<long long>(r.steps));
    std::printf("%-11s %7.3g %10.4g %9zu %10.3gs %9.3gs %11.0f %11.0f %7lld %9s %11.3g\n", r.series.c_str(),
                r.pipe_diameter, r.length, r.spheres, r.placement_s, r.setup_s, r.bytes_per_sphere,
                r.peak_bytes_per_sphere, static_cast<long long>(r.steps), per_rebuild, r.ns_per_particle_step);
  }
}

// ns per particle-step against N, both series on log-log axes, with the figures of the client.
void plot(const std::vector<Result>& results, const std::string& stem) {
  pipeflow::v1::Figure figure;
  figure.set_title("DEM core, one thread: cost per particle-step");
  figure.set_x_axis("spheres N");
  figure.set_y_axis("ns per particle-step");
  figure.set_log_x(true);
  figure.set_log_y(true);
  for (const std::string series : {"long", "wide"}) {
    pipeflow::v1::FigureSeries* points = nullptr;
    for (const Result& r : results) {
      if (r.series != series) continue;
      if (!points) {
        points = figure.add_series();
        points->set_label(series == "long" ? "long: Df 3.5, L grows" : "wide: L 0.54 m, Df grows");
        points->set_curve(true);
      }
      points->add_x(static_cast<double>(r.spheres));
      points->add_y(r.ns_per_particle_step);
    }
  }
  for (const auto& file : pipeflow::client::plot_figure(figure, stem)) std::cout << "wrote " << file.string() << "\n";
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Cost per particle-step, set-up time and memory of the DEM core against the number of spheres"};
  std::vector<std::string> series{"long", "wide"};
  std::vector<double> sizes{1e3, 1e4, 1e5, 1e6};
  Budget budget{3e8, 300, 20000, 400};
  double radial_speed = 0.5;
  int repeat = 1;
  std::string csv, plot_stem;
  app.add_option("--series", series, "long (Df 3.5) and/or wide (L 0.54 m)")
      ->delimiter(',')
      ->check(CLI::IsMember({"long", "wide"}));
  app.add_option("--sizes", sizes, "sphere counts")->delimiter(',');
  app.add_option("--particle-steps", budget.particle_steps, "timed particle-steps per case (steps = this / N)");
  app.add_option("--min-steps", budget.min_steps, "fewest timed steps");
  app.add_option("--max-steps", budget.max_steps, "most timed steps");
  app.add_option("--warmup", budget.warmup, "untimed steps before the timed ones");
  app.add_option("--radial-speed", radial_speed, "initial radial speeds up to this, m/s");
  app.add_option("--repeat", repeat, "runs of each case; each figure is their median")->check(CLI::PositiveNumber);
  app.add_option("--csv", csv, "also write the table as CSV");
  app.add_option("--plot", plot_stem,
                 "draw ns per particle-step against N into STEM.png, .svg and .pdf, the points into STEM.csv");
  CLI11_PARSE(app, argc, argv);
  try {
    if (!plot_stem.empty()) pipeflow::client::check_writable_directory(plot_stem);  // before the cases, not after
  } catch (const std::exception& e) {
    std::cerr << e.what() << "\n";
    return 2;
  }

  std::vector<Result> results;
  print_header();
  for (const std::string& s : series)
    for (double n : sizes) {
      results.push_back(median_of_runs(make_case(s, n), budget, radial_speed, repeat));
      print_rows({results.back()});
      std::fflush(stdout);
    }
  if (!csv.empty()) {
    std::ofstream out(csv);
    out << csv_header() << "\n";
    for (const Result& r : results) out << csv_row(r) << "\n";
  }
  if (!plot_stem.empty()) plot(results, plot_stem);
  return 0;
}
