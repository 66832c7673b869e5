#pragma once
// One run of a prepared scene on this machine: the core's time loop with the flow sampler, the
// statistics, the energy guard, the HDF5 writer and a progress bar as observers; from the start or
// from a checkpoint, with checkpoints on the way when asked.
#include <filesystem>
#include <optional>
#include <ostream>

#include "dem/measurements.h"
#include "pipeflow/v1/service.pb.h"
#include "scene/scene_preparation.h"

namespace pipeflow::worker {

// Watches a run from outside (pipeflow-worker serve streams what it sees to the server).
class RunMonitor {
 public:
  virtual ~RunMonitor() = default;
  // Each sample, numbered from 0 over the whole run (a resumed run goes on with the next number), after
  // the statistics have taken it. Returns false to stop the run (cancelled).
  virtual bool on_sample(std::uint64_t index, const dem::FlowSample& sample, const dem::FlowStatistics& statistics) = 0;
};

// Decides at the run's pause points (every kPauseEvery steps) whether to write a checkpoint, and
// whether to stop there: a signal, a periodic checkpoint, --stop-at.
class RunPauses {
 public:
  enum class Action {
    go_on,
    checkpoint,  // write a checkpoint and go on
    pause,       // write a checkpoint and stop: the run ends paused, its output unfinished
  };
  virtual ~RunPauses() = default;
  virtual Action at_pause_point(const dem::Simulation& sim) = 0;
  // What writing a checkpoint took.
  struct Written {
    std::uintmax_t bytes = 0;
    double seconds = 0;  // wall time, the run's flush included
  };
  // The checkpoint is whole at LocalRunOptions::checkpoint, e.g. to be uploaded.
  virtual void checkpoint_written(const dem::Simulation&, const Written&) {}
};
// Steps between pause points: at most this many steps pass between a signal and the checkpoint.
inline constexpr std::int64_t kPauseEvery = 100;

struct LocalRunOptions {
  std::filesystem::path output;                     // the HDF5 file
  std::optional<std::filesystem::path> save_scene;  // the final state as a scene (state_scene.h)
  std::optional<std::filesystem::path> resume;      // a checkpoint of this scene to go on from
  std::filesystem::path checkpoint;                 // where checkpoints are written (with pauses)
  RunPauses* pauses = nullptr;                      // or no pause points
  std::string origin;                               // the scene's name, for the saved scene
  std::ostream* log = nullptr;                      // progress bar and notes (stderr), or none
  bool interactive = false;                         // log is a terminal: redraw the bar in place
  RunMonitor* monitor = nullptr;                    // or none
  int threads = 1;  // at most, for the core (useful_threads); the result is the same for any number
};

// A team of threads meets twice a step, a few tenths of a microsecond each: with fewer bodies per thread a
// thread gains little or costs more (on two threads, README Threads, 2026-12-18 at two hours: 230 spheres
// 1.4-1.8 times slower, 459 1.05-1.35 times slower, 689 0.95-1.1 times as fast, 1148 1.06-1.3 faster).
inline constexpr std::size_t kMinBodiesPerThread = 500;
// The threads a run of `bodies` bodies uses when `threads` are allowed.
int useful_threads(int threads, std::size_t bodies);

// Writes options.output (and options.save_scene) and returns the summary; returns nothing when the run
// paused (RunPauses::Action::pause), its state then in options.checkpoint and no output written.
// Throws SceneError when the core cannot set the scene up (a fill fraction that cannot be placed),
// runfile::CheckpointError for a checkpoint of another scene or code, dem::InstabilityError when the run
// becomes unstable (the output stays under its partial name, with the samples so far and a snapshot of
// the state that failed).
std::optional<v1::RunSummary> run_local(const scene::PreparedScene& scene, const LocalRunOptions& options);

// Where run_local leaves the output of a run that became unstable.
std::filesystem::path partial_output_path(const std::filesystem::path& output);

}  // namespace pipeflow::worker
