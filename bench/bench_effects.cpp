// What each physical effect costs, single thread, through the core's API: ns per particle-step of the
// benchmark scene (bench/bench_scene.h: Df = 3.5, Vf = 0.15, L = 1 m, N = 2297, with the helix of
// 25 mm so that there are beads) with every effect the scene calls for, then with each switched off in
// turn through Simulation's effects override, and with all of them off (pure Hertz).
//
//   pipeflow_bench_effects [--warmup-time 0.2] [--steps 5000] [--repeat 5] [--smooth]
//
// One run of the full scene for --warmup-time seconds makes the state that every variant starts from:
// its bodies (positions and velocities; the tangential histories start again from zero) become the
// scene's bodies. Each variant then runs 200 untimed steps and --steps timed ones. The variants take
// turns, --repeat rounds of all of them, so that a shared machine's load falls on all alike; each
// figure is the median of its rounds, in CPU time.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "bench_scene.h"
#include "bench_timing.h"
#include "dem/simulation.h"

namespace {

namespace dem = pipeflow::dem;
using pipeflow::bench::cpu_seconds;
using pipeflow::bench::median;

constexpr std::int64_t kSettleSteps = 200;

struct Variant {
  std::string name;
  dem::Effects effects;
  std::vector<double> ns_per_particle_step;
  std::vector<double> rebuilds;
};

std::vector<Variant> variants_of(const dem::Effects& all) {
  std::vector<Variant> v{{"all on", all, {}, {}}};
  auto without = [&](const std::string& name, auto change) {
    dem::Effects e = all;
    change(e);
    v.push_back({name, e, {}, {}});
  };
  without("no normal damping", [](dem::Effects& e) { e.normal_damping = false; });
  without("no force clip", [](dem::Effects& e) { e.normal_force_clip = false; });
  without("no friction, rotation", [](dem::Effects& e) { e.tangential = false; });
  if (all.beads) without("no beads", [](dem::Effects& e) { e.beads = false; });
  without("no gravity", [](dem::Effects& e) { e.gravity = false; });
  without("all off (Hertz)", [](dem::Effects& e) {
    e.normal_damping = false;
    e.normal_force_clip = true;  // without damping the Hertz force cannot pull: the clip is never used
    e.tangential = false;
    e.beads = false;
    e.gravity = false;
  });
  return v;
}

// The scene with the warmed-up state as its bodies.
dem::SceneSpec warmed_up(const dem::SceneSpec& scene, double warmup_time) {
  dem::Simulation sim(scene);
  sim.advance(std::llround(warmup_time / *scene.timestep));
  dem::SceneSpec warm = scene;
  warm.bodies.resize(sim.size());
  for (std::size_t i = 0; i < sim.size(); ++i)
    warm.bodies[i] = {sim.positions()[i], sim.velocities()[i], sim.angular_velocities()[i]};
  return warm;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"ns per particle-step of the benchmark scene with each physical effect switched off in turn"};
  double warmup_time = 0.2;
  std::int64_t steps = 5000;
  int repeat = 5;
  bool smooth = false;
  app.add_option("--warmup-time", warmup_time, "simulated seconds of the full scene before the variants, s");
  app.add_option("--steps", steps, "timed steps of each variant per round")->check(CLI::PositiveNumber);
  app.add_option("--repeat", repeat, "rounds of all variants; each figure is their median")->check(CLI::PositiveNumber);
  app.add_flag("--smooth", smooth, "without the helix (and so without beads)");
  CLI11_PARSE(app, argc, argv);

  dem::SceneSpec scene = pipeflow::bench::benchmark_scene();
  if (!smooth) pipeflow::bench::add_helix(scene);
  const dem::SceneSpec warm = warmed_up(scene, warmup_time);
  const dem::Derived derived = dem::derive(warm);
  std::vector<Variant> variants = variants_of(dem::Simulation(warm, derived).effects());

  for (int round = 0; round < repeat; ++round)
    for (Variant& v : variants) {
      dem::Simulation sim(warm, derived, v.effects);
      sim.advance(kSettleSteps);
      const std::int64_t rebuilds = sim.neighbor_rebuilds();
      const double start = cpu_seconds();
      sim.advance(steps);
      const double elapsed = cpu_seconds() - start;
      v.ns_per_particle_step.push_back(1e9 * elapsed / (static_cast<double>(steps) * static_cast<double>(sim.size())));
      v.rebuilds.push_back(static_cast<double>(sim.neighbor_rebuilds() - rebuilds));
    }

  std::printf("%zu spheres, %zu beads, from t = %g s, %lld steps x %d rounds (median CPU time)\n", derived.particles,
              derived.wall.beads.size(), warmup_time, static_cast<long long>(steps), repeat);
  std::printf("%-22s %10s %10s %8s %10s\n", "effects", "ns/p-step", "vs all on", "ratio", "rebuilds");
  const double all_on = median(variants.front().ns_per_particle_step);
  for (const Variant& v : variants) {
    const double ns = median(v.ns_per_particle_step);
    std::printf("%-22s %10.3g %+10.3g %8.2f %10.0f\n", v.name.c_str(), ns, ns - all_on, ns / all_on,
                median(v.rebuilds));
  }
  return 0;
}
