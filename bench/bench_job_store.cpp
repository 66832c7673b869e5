// Throughput of the job queue: claim and complete no-op jobs (jobs per second) on a database file, with
// synchronous FULL (the default: every commit reaches the disk) and NORMAL. Each job costs two write
// transactions, the claim and the completion.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "job_store.h"

namespace {

using pipeflow::server::JobStore;
using pipeflow::server::SceneToRun;
using pipeflow::server::Timestamp;
namespace sqlite = pipeflow::server::sqlite;

template <class T>
T value_of(pipeflow::server::Result<T> result) {
  if (!result.ok()) throw std::runtime_error(result.status().message());
  return std::move(result).value();
}

void claim_and_complete(benchmark::State& state, sqlite::Synchronous synchronous) {
  const auto dir = std::filesystem::temp_directory_path() / ("pipeflow-bench-job-store-" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  {
    JobStore store = value_of(JobStore::open(dir / "jobs.db", {.synchronous = synchronous}));
    // One queued job for every iteration the benchmark may run, queued before the clock starts.
    std::vector<SceneToRun> scenes;
    for (benchmark::IterationCount n = 0; n < state.max_iterations; ++n) {
      scenes.push_back({.text = "run { duration: 0.001 }", .resolved_text = "run { duration: 0.001 }",
                        .code_version = "bench", .hash = static_cast<std::uint64_t>(n)});
    }
    const Timestamp now{std::chrono::milliseconds(1'800'000'000'000)};
    value_of(store.create_sweep("bench", scenes, false, now));

    for (auto _ : state) {
      const auto claimed = value_of(store.claim("bench-worker", "bench", std::chrono::seconds(60), now));
      if (!claimed) throw std::runtime_error("the queue ran dry");
      benchmark::DoNotOptimize(value_of(store.complete(claimed->job.id, claimed->token, "noop.h5", "{}", now)));
    }
  }
  std::filesystem::remove_all(dir);
  state.counters["jobs_per_second"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

// Real time: the cost is waiting for the disk, not the CPU.
BENCHMARK_CAPTURE(claim_and_complete, synchronous_full, sqlite::Synchronous::full)
    ->UseRealTime()
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(claim_and_complete, synchronous_normal, sqlite::Synchronous::normal)
    ->UseRealTime()
    ->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
