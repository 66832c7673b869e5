// Particle-steps per second of the DEM core through its own API (no worker, no I/O), on one thread and
// on each number of threads up to the cores it may use:
// the benchmark scene of docs/physics.md and issue 2, Df = 3.5, Vf = 0.15 (N = 2297), L = 1 m, d = 1.2 mm,
// without texture and with a helix of wavelength 25 mm, on the paper's model and on the stock
// LIGGGHTS model that bench/compare_liggghts.sh compares against.
//
//   pipeflow_bench_core [--benchmark_filter=helix] [--benchmark_min_time=2] [--benchmark_repetitions=5]
//
// Each case starts from the random filling (v_z = 0), runs `kWarmup` steps untimed (the first
// neighbour build and the start of the fall), then times blocks of `kBlock` steps. The flow is still
// accelerating then, so the figures are those of a dilute falling packing, not of the steady state:
// compare_liggghts.sh times the steady state.
#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>

#include "common/usable_cores.h"
#include "dem/scene_spec.h"
#include "dem/simulation.h"

namespace {

namespace dem = pipeflow::dem;

constexpr std::int64_t kWarmup = 2000;
constexpr std::int64_t kBlock = 200;

enum class Model { paper, liggghts };

dem::SceneSpec bench_scene(bool helix, Model model) {
  dem::SceneSpec s;
  s.seed = 1;
  s.particle_diameter = 1.2e-3;
  const double d = s.particle_diameter;
  s.pipe_diameter = 3.5 * d;
  s.pipe_length = 1.0;
  // N = Vf pipe volume / sphere volume = 1.5 Vf Df^2 L / d.
  s.count = static_cast<std::size_t>(std::lround(1.5 * 0.15 * 3.5 * 3.5 * s.pipe_length / d));
  s.material.density = 2650;
  s.material.young_modulus = 1e8;
  s.material.poisson_ratio = 0.24;
  s.material.friction = 0.5;
  s.material.restitution = 0.5;
  if (model == Model::liggghts) {
    s.material.normal_damping = dem::NormalDamping::constant_restitution;
    s.material.friction_cap = dem::FrictionCap::spring;
    s.material.normal_force_clip = false;  // LIGGGHTS' default `limitForce off`, as bench/liggghts/pipe.in
  }
  if (helix) {
    s.texture.kind = dem::TextureKind::helix;
    s.texture.wavelength = 0.025;
    s.texture.beads_per_wavelength = 44;
    s.texture.bead_diameter_ratio = 0.1;
  }
  s.timestep = 6e-7;
  s.gravity = 9.81;
  s.duration = 10.0;  // only bounds the run; the benchmark advances step by step
  return s;
}

// state.range(0): the threads the run uses.
void BM_Steps(benchmark::State& state, bool helix, Model model) {
  dem::Simulation sim(bench_scene(helix, model));
  sim.set_threads(static_cast<int>(state.range(0)));
  sim.advance(kWarmup);
  const auto rebuilds_before = sim.neighbor_rebuilds();
  std::int64_t steps = 0;
  for (auto _ : state) {
    sim.advance(kBlock);
    steps += kBlock;
  }
  const double particle_steps = static_cast<double>(sim.size()) * static_cast<double>(steps);
  state.counters["particles"] = static_cast<double>(sim.size());
  state.counters["beads"] = static_cast<double>(sim.wall().beads.size());
  state.counters["particle_steps/s"] = benchmark::Counter(particle_steps, benchmark::Counter::kIsRate);
  state.counters["steps/rebuild"] =
      static_cast<double>(steps) / std::max<std::int64_t>(1, sim.neighbor_rebuilds() - rebuilds_before);
}

BENCHMARK_CAPTURE(BM_Steps, no_texture/liggghts_model, false, Model::liggghts)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Steps, helix/liggghts_model, true, Model::liggghts)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Steps, no_texture/paper_model, false, Model::paper)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Steps, helix/paper_model, true, Model::paper)->Arg(1)->Unit(benchmark::kMillisecond);
// The paper's model on 1, 2, ... threads, up to the cores this process may use: rates over wall time,
// so that each one's ratio to the first is the speed-up (`--benchmark_filter=threads`).
BENCHMARK_CAPTURE(BM_Steps, threads/helix/paper_model, true, Model::paper)
    ->DenseRange(1, pipeflow::usable_cores())
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
