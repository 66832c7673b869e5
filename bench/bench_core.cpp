// Particle-steps per second of the DEM core through its own API (no worker, no I/O), on one thread and
// on each number of threads up to the cores it may use:
// the benchmark scene of docs/physics.md and issue 2, Df = 3.5, Vf = 0.15 (N = 2297), L = 1 m, d = 1.2 mm,
// without texture and with a helix of wavelength 25 mm, on the paper's model and on the stock
// LIGGGHTS model that bench/compare_liggghts.sh compares against.
//
//   pipeflow_bench_core [--benchmark_filter=helix] [--benchmark_min_time=2] [--benchmark_repetitions=5]
//   pipeflow_bench_core --benchmark_filter=Meeting   what a team's meeting costs, against libgomp's barrier
//
// Each case starts from the random filling (v_z = 0), runs `kWarmup` steps untimed (the first
// neighbour build and the start of the fall), then times blocks of `kBlock` steps. The flow is still
// accelerating then, so the figures are those of a dilute falling packing, not of the steady state:
// compare_liggghts.sh times the steady state.
#include <benchmark/benchmark.h>

#include <memory>
#include <thread>
#include <vector>

#include "bench_scene.h"
#include "common/usable_cores.h"
#include "dem/simulation.h"
#include "dem/team.h"

namespace {

namespace dem = pipeflow::dem;

constexpr std::int64_t kWarmup = 2000;
constexpr std::int64_t kBlock = 200;

enum class Model { paper, liggghts };

dem::SceneSpec bench_scene(bool helix, Model model) {
  dem::SceneSpec s = pipeflow::bench::benchmark_scene();
  if (model == Model::liggghts) {
    s.material.normal_damping = dem::NormalDamping::constant_restitution;
    s.material.friction_cap = dem::FrictionCap::spring;
    s.material.normal_force_clip = false;  // LIGGGHTS' default `limitForce off`, as bench/liggghts/pipe.in
  }
  if (helix) pipeflow::bench::add_helix(s);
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

// The machine's ceiling for threads: state.range(0) runs of the same scene side by side, one thread
// each and nothing shared, rates over wall time summed over the runs. A team of k threads cannot beat
// k independent runs, so where these do not add up (cores that share one physical core, a host that
// time-slices them) no thread count can pay either.
void BM_IndependentRuns(benchmark::State& state) {
  const auto runs = static_cast<std::size_t>(state.range(0));
  std::vector<std::unique_ptr<dem::Simulation>> sims;
  for (std::size_t k = 0; k < runs; ++k) {
    sims.push_back(std::make_unique<dem::Simulation>(bench_scene(true, Model::paper)));
    sims.back()->advance(kWarmup);
  }
  std::int64_t steps = 0;
  for (auto _ : state) {
    std::vector<std::jthread> threads;
    for (auto& sim : sims) threads.emplace_back([&sim] { sim->advance(kBlock); });
    threads.clear();  // joins
    steps += kBlock;
  }
  const double particle_steps = static_cast<double>(runs * sims.front()->size()) * static_cast<double>(steps);
  state.counters["particle_steps/s"] = benchmark::Counter(particle_steps, benchmark::Counter::kIsRate);
}

// What one meeting of a team costs: state.range(0) threads meeting with nothing in between, at a
// dem::Meeting, as a team does twice a step, or at libgomp's barrier, the reference. Seconds per meeting.
void BM_Meeting(benchmark::State& state, bool omp_barrier) {
  const int threads = static_cast<int>(state.range(0));
  dem::Meeting meeting;
  constexpr int kMeetings = 20000;
  for (auto _ : state) {
#pragma omp parallel num_threads(threads)
    for (int k = 0; k < kMeetings; ++k) {
      if (omp_barrier) {
#pragma omp barrier
      } else {
        meeting.wait(threads);
      }
    }
  }
  state.counters["per_meeting"] =
      benchmark::Counter(kMeetings, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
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
BENCHMARK_CAPTURE(BM_Meeting, threads/meeting, false)->DenseRange(2, pipeflow::usable_cores())->UseRealTime();
BENCHMARK_CAPTURE(BM_Meeting, threads/omp_barrier, true)->DenseRange(2, pipeflow::usable_cores())->UseRealTime();
BENCHMARK(BM_IndependentRuns)
    ->Name("BM_IndependentRuns/threads/helix/paper_model")
    ->DenseRange(1, pipeflow::usable_cores())
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
