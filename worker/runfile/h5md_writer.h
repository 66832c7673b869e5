#pragma once
// Writes one run into an HDF5 file in the H5MD 1.1 layout, as observers on the time loop: particle
// snapshots (a dem::Observer) and the flow samples (a dem::SampleSink fed by dem::FlowSampler). Every
// time-dependent dataset is chunked, compressed and grows as data arrives, so a long run holds little
// in memory and a run that fails leaves the data written so far.
// The layout, and the name of every group and dataset, are in h5md_format.h.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "dem/measurements.h"
#include "dem/observer.h"
#include "dem/simulation.h"
#include "scene/derived_values.h"

namespace pipeflow::runfile {

struct RunDescription {
  std::string author;           // who ran it (h5md/author/name)
  std::string author_email;     // h5md/author/email; empty: none
  std::string code_identity;    // of pipeflow-worker (h5md/creator/version and the root's attribute)
  std::string scene_given;      // text format, as read (after overrides)
  std::string scene_resolved;   // text format, with every default applied
  std::string scene_json;       // scene_resolved in protobuf's JSON mapping
  std::vector<v1::DerivedValue> derived;
  std::vector<std::string> effects;          // after the startup (or throughout)
  std::vector<std::string> startup_effects;  // during the startup; empty without one
};

class H5mdWriter : public dem::Observer, public dem::SampleSink {
 public:
  // Creates the file under a temporary name (partial_path()); commit() gives it its final name.
  // Snapshots are taken every snapshot_steps steps (0: the final state only); samples come every
  // sample_steps steps (the FlowSampler's interval), which sizes their datasets' chunks.
  H5mdWriter(std::filesystem::path path, const dem::Simulation& sim, const RunDescription& description,
             std::int64_t snapshot_steps, std::int64_t sample_steps);
  // What the writer's next calls depend on, for an exact restart.
  struct State {
    std::int64_t last_snapshot_step = -1;
  };
  State state() const { return {last_snapshot_step_}; }
  // Goes on with the file of a run so far, already at partial_path() (a checkpoint's copy of it).
  H5mdWriter(std::filesystem::path path, const dem::Simulation& sim, std::int64_t snapshot_steps,
             const State& resumed);
  // Closes the file; without commit() it stays under partial_path() with what was written.
  ~H5mdWriter() override;
  H5mdWriter(const H5mdWriter&) = delete;
  H5mdWriter& operator=(const H5mdWriter&) = delete;

  std::int64_t interval() const override { return snapshot_steps_; }
  bool observe(const dem::Simulation& sim) override;
  void finish(const dem::Simulation& sim) override;
  bool on_sample(const dem::FlowSample& sample) override;

  // Writes everything so far to the file, so that a copy of it is a valid file (a checkpoint).
  void flush();
  // Closes the file and renames it to its final path.
  void commit();
  const std::filesystem::path& partial_path() const { return partial_path_; }
  static std::filesystem::path partial_path_for(const std::filesystem::path& path) { return path.string() + ".partial"; }

 private:
  void write_snapshot(const dem::Simulation& sim);
  void flush_now_and_then();

  struct File;  // the HDF5 objects, kept out of this header
  std::filesystem::path path_, partial_path_;
  std::int64_t snapshot_steps_;
  std::int64_t last_snapshot_step_ = -1;
  std::unique_ptr<File> file_;
};

}  // namespace pipeflow::runfile
