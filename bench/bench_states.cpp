// ns per particle-step of the DEM core from given states, beside what the state holds
// that the cost follows: contacts per sphere (with spheres, the wall and beads) and steps per
// neighbour-list rebuild. For a jammed packing against a flowing one of the same scene: save each
// state with `pipeflow-worker run SCENE --set run.duration=T --save-scene STATE` and compare
//
//   pipeflow_bench_states FLOWING.scene JAMMED.scene [--steps 20000] [--repeat 3] [--threads 1] [--wall-clock]
//
// Each state runs `--steps` steps after 1000 untimed ones (which start the tangential histories that a
// saved scene does not keep), --repeat rounds of all states taking turns; the figures are medians, in
// CPU time of this process on one thread, which a shared machine's load disturbs less than the wall
// clock, and in wall-clock time on a team of --threads (or always, with --wall-clock: for the ratio of
// a team to one thread, both on the same clock).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "bench_timing.h"
#include "dem/neighbor_list.h"
#include "dem/simulation.h"
#include "scene/scene_file.h"
#include "scene/scene_preparation.h"

namespace {

namespace dem = pipeflow::dem;
using pipeflow::bench::cpu_seconds;
using pipeflow::bench::median;
using pipeflow::bench::wall_seconds;

constexpr std::int64_t kSettleSteps = 1000;

// Contacts per sphere at the current positions: each sphere pair counts for both spheres. `listed`:
// pairs within the neighbour list's cutoff (contact distance plus skin), each counted once, as the
// list holds them.
struct Contacts {
  double spheres = 0, wall = 0, beads = 0, listed = 0;
};

Contacts count_contacts(const dem::Simulation& sim) {
  const auto& x = sim.positions();
  const double d = sim.scene().particle_diameter, r = 0.5 * d, length = sim.scene().pipe_length;
  const dem::WallGeometry& wall = sim.wall();
  const double bead_reach = r + 0.5 * wall.bead_diameter;
  const double cutoff = d + sim.scene().neighbor_skin * d;
  Contacts c;
  for (std::size_t i = 0; i < x.size(); ++i) {
    for (std::size_t j = i + 1; j < x.size(); ++j) {
      Eigen::Vector3d gap = x[i] - x[j];
      gap.z() = dem::wrap_axial(gap.z(), length);
      if (gap.squaredNorm() < d * d) c.spheres += 2;
      if (gap.squaredNorm() < cutoff * cutoff) c.listed += 1;
    }
    if (x[i].head<2>().norm() > 0.5 * wall.diameter - r) c.wall += 1;
    for (const Eigen::Vector3d& b : wall.beads) {
      Eigen::Vector3d gap = x[i] - b;
      gap.z() = dem::wrap_axial(gap.z(), length);
      if (gap.squaredNorm() < bead_reach * bead_reach) c.beads += 1;
    }
  }
  const double n = static_cast<double>(x.size());
  return {c.spheres / n, c.wall / n, c.beads / n, c.listed / n};
}

struct State {
  std::string file;
  pipeflow::scene::PreparedScene prepared;
  std::vector<double> ns_per_particle_step;
  std::int64_t rebuilds = 0;
  Contacts contacts;
  double mean_speed = 0;  // m/s, of |v| at the start of the timed steps
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"ns per particle-step from given states, with their contacts per sphere and steps per rebuild"};
  std::vector<std::string> files;
  std::int64_t steps = 20000;
  int repeat = 3;
  int threads = 1;
  bool wall_clock = false;
  app.add_option("states", files, "scene files, e.g. states written by pipeflow-worker --save-scene")->required();
  app.add_option("--steps", steps, "timed steps of each state per round")->check(CLI::PositiveNumber);
  app.add_option("--repeat", repeat, "rounds of all states; each figure is their median")->check(CLI::PositiveNumber);
  app.add_option("--threads", threads, "threads each state runs on; more than one is timed by the wall clock")
      ->check(CLI::PositiveNumber);
  app.add_flag("--wall-clock", wall_clock, "time one thread by the wall clock too, as a team is");
  CLI11_PARSE(app, argc, argv);
  const bool by_wall_clock = wall_clock || threads > 1;

  std::vector<State> states;
  for (const std::string& file : files)
    states.push_back({file, pipeflow::scene::prepare_scene(pipeflow::scene::read_scene_file(file)), {}, 0, {}, 0});

  for (int round = 0; round < repeat; ++round)
    for (State& s : states) {
      dem::Simulation sim(s.prepared.spec, s.prepared.derived);
      sim.set_threads(threads);
      sim.advance(kSettleSteps);
      if (round == 0) {
        s.contacts = count_contacts(sim);
        for (const Eigen::Vector3d& v : sim.velocities()) s.mean_speed += v.norm() / static_cast<double>(sim.size());
      }
      const std::int64_t rebuilds = sim.neighbor_rebuilds();
      const auto now = by_wall_clock ? wall_seconds : cpu_seconds;
      const double start = now();
      sim.advance(steps);
      s.ns_per_particle_step.push_back(1e9 * (now() - start) /
                                       (static_cast<double>(steps) * static_cast<double>(sim.size())));
      s.rebuilds = sim.neighbor_rebuilds() - rebuilds;
    }

  std::printf("%lld steps x %d rounds on %d thread%s (median %s time)\n", static_cast<long long>(steps), repeat,
              threads, threads == 1 ? "" : "s", by_wall_clock ? "wall-clock" : "CPU");
  std::printf("%-40s %7s %7s %10s %9s %9s %9s %9s %10s\n", "state", "spheres", "beads", "ns/p-step", "c/sphere",
              "wall c/s", "bead c/s", "listed/s", "steps/reb");
  for (const State& s : states) {
    char per_rebuild[32];
    if (s.rebuilds > 0)
      std::snprintf(per_rebuild, sizeof per_rebuild, "%.0f", static_cast<double>(steps) / static_cast<double>(s.rebuilds));
    else
      std::snprintf(per_rebuild, sizeof per_rebuild, ">%lld", static_cast<long long>(steps));
    std::printf("%-40s %7zu %7zu %10.3g %9.2f %9.2f %9.2f %9.2f %10s   <|v|> = %.3g m/s\n", s.file.c_str(),
                s.prepared.derived.particles, s.prepared.derived.wall.beads.size(), median(s.ns_per_particle_step),
                s.contacts.spheres, s.contacts.wall, s.contacts.beads, s.contacts.listed, per_rebuild, s.mean_speed);
  }
  return 0;
}
