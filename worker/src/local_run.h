#pragma once
// One run of a prepared scene on this machine: the core's time loop with the flow sampler, the
// statistics, the energy guard, the HDF5 writer and a progress bar as observers.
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
  // Each sample, after the statistics have taken it. Returns false to stop the run (cancelled).
  virtual bool on_sample(const dem::FlowSample& sample, const dem::FlowStatistics& statistics) = 0;
};

struct LocalRunOptions {
  std::filesystem::path output;                     // the HDF5 file
  std::optional<std::filesystem::path> save_state;  // the final state as a scene
  std::string origin;                               // the scene's name, for the saved state
  std::ostream* log = nullptr;                      // progress bar and notes (stderr), or none
  bool interactive = false;                         // log is a terminal: redraw the bar in place
  RunMonitor* monitor = nullptr;                    // or none
};

// Writes options.output (and options.save_state) and returns the summary. Throws SceneError when the
// core cannot set the scene up (a fill fraction that cannot be placed), dem::InstabilityError when the
// run becomes unstable (the output stays under its partial name, with the samples so far and a
// snapshot of the state that failed).
v1::RunSummary run_local(const scene::PreparedScene& scene, const LocalRunOptions& options);

// Where run_local leaves the output of a run that became unstable.
std::filesystem::path partial_output_path(const std::filesystem::path& output);

}  // namespace pipeflow::worker
