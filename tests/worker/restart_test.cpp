// Exact restart: a run stopped and resumed from its checkpoints, any number of times and at any pause
// point (in the startup, right after the wall switch, in steady flow, during a jam), writes bitwise the
// run file and the summary of the run that did not stop; a checkpoint of another scene, or a damaged
// one, is refused.
#include <gtest/gtest.h>

#include <fstream>
#include <map>

#include "identity/code_identity.h"
#include "local_run.h"
#include "runfile/checkpoint.h"
#include "scene/scene_file.h"
#include "support/h5_datasets.h"
#include "support/test_support.h"

namespace pipeflow::worker {
namespace {

using testing::expect_same_datasets;
using testing::ScratchDir;

// The summary without its wall times.
std::string without_wall_times(v1::RunSummary summary) {
  summary.clear_wall_time();
  summary.clear_wall_time_outside_core();
  summary.clear_particle_steps_per_second();
  return summary.SerializeAsString();
}

// Asks for a pause at the first pause point at or after `time`, or a checkpoint there and going on.
class StopAt : public RunPauses {
 public:
  StopAt(double time, Action action) : time_(time), action_(action) {}
  Action at_pause_point(const dem::Simulation& sim) override {
    if (done_ || sim.time() < time_) return Action::go_on;
    done_ = true;
    return action_;
  }
  void checkpoint_written(const dem::Simulation& sim, const Written& written) override {
    step = sim.step();
    bytes = written.bytes;
  }
  std::int64_t step = -1;
  std::uintmax_t bytes = 0;

 private:
  double time_;
  Action action_;
  bool done_ = false;
};

scene::PreparedScene prepare(const std::string& example, const std::vector<std::string>& overrides) {
  v1::Scene scene = scene::read_scene_file(std::filesystem::path(PIPEFLOW_EXAMPLES_DIR) / example);
  for (const std::string& o : overrides) scene::apply_override(scene, o);
  return scene::prepare_scene(scene);
}

v1::RunSummary run_whole(const scene::PreparedScene& scene, const std::filesystem::path& output) {
  LocalRunOptions options;
  options.output = output;
  return run_local(scene, options).value();
}

// Stops at each of the times in turn, resuming from the checkpoint each time, then runs to the end.
v1::RunSummary run_in_parts(const scene::PreparedScene& scene, const ScratchDir& dir, const std::vector<double>& stops) {
  LocalRunOptions options;
  options.output = dir / "parts.h5";
  for (std::size_t k = 0; k <= stops.size(); ++k) {
    StopAt pauses(k < stops.size() ? stops[k] : 1e9, RunPauses::Action::pause);
    options.pauses = &pauses;
    options.checkpoint = dir / ("state" + std::to_string(k) + ".h5");
    const std::optional<v1::RunSummary> summary = run_local(scene, options);
    if (k == stops.size()) return summary.value();
    EXPECT_FALSE(summary) << "the run did not stop at t = " << stops[k];
    EXPECT_GT(pauses.step, 0);
    EXPECT_FALSE(std::filesystem::exists(options.output)) << "a paused run leaves its state, not an output";
    options.resume = options.checkpoint;
  }
  return {};
}

// The paper's model through a helical startup (0.05 s) into the smooth pipe.
const std::vector<std::string> kHelixStartup = {"run.startup.duration=0.05", "run.duration=0.12",
                                                "measure.snapshot_interval=0.03", "measure.settle_time=0.08"};

TEST(Restart, StoppedInTheStartupAfterTheSwitchAndInTheFlowIsBitwiseTheWholeRun) {
  ScratchDir dir;
  const scene::PreparedScene scene = prepare("df2.5-jamming-short.scene", kHelixStartup);
  ASSERT_GT(scene.derived.startup_steps, 0);
  const v1::RunSummary whole = run_whole(scene, dir / "whole.h5");
  const double after_switch = scene.derived.startup_steps * scene.derived.timestep + 1e-6;
  const v1::RunSummary parts = run_in_parts(scene, dir, {0.02, after_switch, 0.1});
  expect_same_datasets(dir / "whole.h5", dir / "parts.h5");
  EXPECT_EQ(without_wall_times(whole), without_wall_times(parts));
}

TEST(Restart, StoppedAmongTheBeadsOfAHelixIsBitwiseTheWholeRun) {
  ScratchDir dir;
  const scene::PreparedScene scene = prepare(
      "df2.5-helix23-short.scene", {"run.duration=0.1", "measure.snapshot_interval=0.03", "measure.settle_time=0.05"});
  const v1::RunSummary whole = run_whole(scene, dir / "whole.h5");
  const v1::RunSummary parts = run_in_parts(scene, dir, {0.0001, 0.04, 0.07});
  expect_same_datasets(dir / "whole.h5", dir / "parts.h5");
  EXPECT_EQ(without_wall_times(whole), without_wall_times(parts));
}

TEST(Restart, StoppedWhileTheJamCriterionRunsIsBitwiseTheWholeRun) {
  // With a jam speed above any flow, every sample counts towards a jam: stopped before the jam is
  // declared (below the speed since t = 0) and after it (t = 0.03 s on), the criterion goes on as it was.
  ScratchDir dir;
  const scene::PreparedScene scene =
      prepare("df2.5-helix23-short.scene", {"run.duration=0.08", "measure.settle_time=0.02", "measure.jam.speed=100",
                                            "measure.jam.duration=0.03", "measure.jam.continue_after_jam=true"});
  const v1::RunSummary whole = run_whole(scene, dir / "whole.h5");
  ASSERT_TRUE(whole.jammed());
  const v1::RunSummary parts = run_in_parts(scene, dir, {0.015, 0.05});
  expect_same_datasets(dir / "whole.h5", dir / "parts.h5");
  EXPECT_EQ(without_wall_times(whole), without_wall_times(parts));
}

TEST(Restart, AResumedPeriodicCheckpointIsBitwiseTheWholeRun) {
  // A checkpoint on the way changes nothing, and a run lost after it (a killed worker) goes on from it.
  ScratchDir dir;
  const scene::PreparedScene scene = prepare("df2.5-jamming-short.scene", kHelixStartup);
  const v1::RunSummary whole = run_whole(scene, dir / "whole.h5");
  StopAt checkpoint_once(0.07, RunPauses::Action::checkpoint);
  LocalRunOptions options;
  options.output = dir / "checkpointed.h5";
  options.checkpoint = dir / "state.h5";
  options.pauses = &checkpoint_once;
  const v1::RunSummary checkpointed = run_local(scene, options).value();
  EXPECT_GT(checkpoint_once.bytes, 0u);
  expect_same_datasets(dir / "whole.h5", dir / "checkpointed.h5");
  EXPECT_EQ(without_wall_times(whole), without_wall_times(checkpointed));

  LocalRunOptions resumed;
  resumed.output = dir / "resumed.h5";
  resumed.resume = dir / "state.h5";
  const v1::RunSummary from_checkpoint = run_local(scene, resumed).value();
  expect_same_datasets(dir / "whole.h5", dir / "resumed.h5");
  EXPECT_EQ(without_wall_times(whole), without_wall_times(from_checkpoint));
  // The time outside the core's steps, like the wall time, counts both parts: some (the samples were
  // written), never more than the wall time.
  EXPECT_GT(from_checkpoint.wall_time_outside_core(), 0);
  EXPECT_LT(from_checkpoint.wall_time_outside_core(), from_checkpoint.wall_time());
}

TEST(Restart, ACheckpointOfAnotherSceneOrDamagedIsRefused) {
  ScratchDir dir;
  const scene::PreparedScene scene = prepare("df2.5-helix23-short.scene", {"run.duration=0.02", "measure.settle_time=0"});
  StopAt stop(0.01, RunPauses::Action::pause);
  LocalRunOptions options;
  options.output = dir / "run.h5";
  options.checkpoint = dir / "state.h5";
  options.pauses = &stop;
  ASSERT_FALSE(run_local(scene, options));
  const runfile::CheckpointInfo info = runfile::read_checkpoint_info(dir / "state.h5");
  EXPECT_EQ(info.step, stop.step);
  EXPECT_EQ(info.code, code_identity());

  LocalRunOptions resume;
  resume.output = dir / "resumed.h5";
  resume.resume = dir / "state.h5";
  const scene::PreparedScene other = prepare("df2.5-helix23-short.scene", {"run.duration=0.02", "measure.settle_time=0", "seed=2"});
  EXPECT_THROW(run_local(other, resume), runfile::CheckpointError);

  // Cut short: not an HDF5 file any more.
  std::filesystem::resize_file(dir / "state.h5", std::filesystem::file_size(dir / "state.h5") / 2);
  EXPECT_THROW(run_local(scene, resume), runfile::CheckpointError);
  // A run file without a state.
  run_whole(scene, dir / "whole.h5");
  resume.resume = dir / "whole.h5";
  EXPECT_THROW(runfile::read_checkpoint_info(dir / "whole.h5"), runfile::CheckpointError);
}

}  // namespace
}  // namespace pipeflow::worker
