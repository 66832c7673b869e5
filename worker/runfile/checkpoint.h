#pragma once
// Checkpoints: a copy of a run's file so far with the run's exact state in its group checkpoint/
// (h5md_format.h), so that one file is all a run needs to go on, on this machine or another, bitwise
// as if it had not stopped. pipeflow-worker run --save-state and --resume, and the service's
// checkpoints, use this one format.
#include <cstdint>
#include <filesystem>
#include <string>

#include "dem/measurements.h"
#include "dem/saved_state.h"
#include "runfile/h5md_writer.h"

namespace pipeflow::runfile {

// Everything a run's trajectory and measurements depend on beyond its scene.
struct RunCheckpoint {
  dem::SavedState simulation;
  dem::FlowSampler::State sampler;
  dem::EnergyGuard::State energy_guard;
  dem::FlowStatistics::State statistics;
  H5mdWriter::State writer;
  std::uint64_t samples = 0;  // flow samples so far
  double wall_time = 0;       // s of the time loop so far, over every part of the run
  double wall_time_outside_core = 0;  // s of it not in the core's steps
};

class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// What a checkpoint says of itself, read without its state.
struct CheckpointInfo {
  std::string code;            // the code identity that wrote it
  std::string scene_given;     // the run file's parameters
  std::string scene_resolved;
  std::int64_t step = 0;
  double time = 0;             // s
};

// Writes `checkpoint` from the flushed run file at run_file and the state, under a partial name that
// is renamed at the end, so that a checkpoint is whole or absent. Returns its size in bytes.
std::uintmax_t write_checkpoint(const std::filesystem::path& checkpoint, const std::filesystem::path& run_file,
                                const RunCheckpoint& state, const std::string& code, double time);

// Throws CheckpointError when the file is not a checkpoint.
CheckpointInfo read_checkpoint_info(const std::filesystem::path& checkpoint);

// Places the run file so far at run_file (the checkpoint without its state) and returns the state.
// Throws CheckpointError when the file is not a checkpoint or its state does not load.
RunCheckpoint resume_from(const std::filesystem::path& checkpoint, const std::filesystem::path& run_file);

}  // namespace pipeflow::runfile
