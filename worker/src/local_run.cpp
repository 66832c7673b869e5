#include "local_run.h"

#include <chrono>
#include <cmath>
#include <cstdlib>

#include "dem/errors.h"
#include "dem/measurements.h"
#include "identity/code_identity.h"
#include "runfile/h5md_writer.h"
#include "progress_bar.h"
#include "scene/scene_file.h"
#include "state_file.h"

namespace pipeflow::worker {

namespace {
// Steps between observations `interval` seconds apart (at least one); 0 stays 0 (start and end only).
std::int64_t steps_between(double interval, double timestep) {
  return interval > 0 ? std::max<std::int64_t>(1, std::llround(interval / timestep)) : 0;
}

runfile::RunDescription describe(const scene::PreparedScene& scene) {
  const char* user = std::getenv("USER");
  runfile::RunDescription d;
  d.author = user != nullptr ? user : "unknown";
  d.creator_version = code_identity();
  d.scene_given = scene::print_scene(scene.given);
  d.scene_resolved = scene::print_scene(scene.resolved);
  d.derived = scene::derived_values(scene.derived);
  d.effects = dem::Effects::for_scene(scene.spec, scene.derived.wall).names();
  if (scene.derived.startup_steps > 0)
    d.startup_effects = dem::Effects::for_scene(scene.spec, scene.derived.startup_wall).names();
  return d;
}

// Hands each sample with the statistics to a RunMonitor.
class MonitorSink : public dem::SampleSink {
 public:
  MonitorSink(RunMonitor& monitor, const dem::FlowStatistics& statistics)
      : monitor_(monitor), statistics_(statistics) {}
  bool on_sample(const dem::FlowSample& sample) override { return monitor_.on_sample(sample, statistics_); }

 private:
  RunMonitor& monitor_;
  const dem::FlowStatistics& statistics_;
};
}  // namespace

std::filesystem::path partial_output_path(const std::filesystem::path& output) {
  return runfile::H5mdWriter::partial_path_for(output);
}

v1::RunSummary run_local(const scene::PreparedScene& scene, const LocalRunOptions& options) {
  // The core places the particles here and refuses a fill it cannot place: a bad scene.
  std::optional<dem::Simulation> constructed;
  try {
    constructed.emplace(scene.spec, scene.derived);
  } catch (const dem::ConfigError& e) {
    throw scene::SceneError("particles", e.what());
  }
  dem::Simulation& sim = *constructed;
  const dem::Derived& derived = sim.derived();
  const runfile::RunDescription description = describe(scene);

  runfile::H5mdWriter writer(options.output, sim, description,
                    steps_between(scene.spec.snapshot_interval, derived.timestep));
  // Without gravity nothing drives a flow, so a still packing is not a jam.
  dem::FlowStatistics statistics(derived.settle_time, scene.spec.jam, /*detect_jams=*/scene.spec.gravity != 0);
  dem::EnergyGuard energy_guard;
  // The writer first, so that the file holds the sample on which the energy guard stops a run.
  std::vector<dem::SampleSink*> sinks{&writer, &energy_guard, &statistics};
  std::optional<MonitorSink> monitor;
  if (options.monitor != nullptr) sinks.push_back(&monitor.emplace(*options.monitor, statistics));
  dem::FlowSampler sampler(steps_between(scene.spec.sample_interval, derived.timestep), derived.slabs, sinks);
  std::vector<dem::Observer*> observers{&sampler, &writer};
  std::optional<ProgressBar> progress;
  if (options.log != nullptr) observers.push_back(&progress.emplace(*options.log, options.interactive, sim));

  const auto started = std::chrono::steady_clock::now();
  dem::RunOutcome outcome;
  try {
    outcome = dem::run(sim, observers);
  } catch (const dem::InstabilityError&) {
    writer.finish(sim);  // the state that failed, for inspection
    if (options.log != nullptr)
      *options.log << "\nthe data written so far is in " << writer.partial_path().string() << '\n';
    throw;
  }
  const double wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  writer.commit();

  v1::RunSummary s;
  s.set_particles(sim.size());
  s.set_steps(sim.step());
  s.set_simulated_time(sim.time());
  s.set_wall_time(wall_time);
  s.set_particle_steps_per_second(
      wall_time > 0 ? static_cast<double>(s.particles()) * static_cast<double>(s.steps()) / wall_time : 0);
  s.set_samples(statistics.samples());
  s.set_settle_time(derived.settle_time);
  s.set_mean_axial_velocity(statistics.mean_axial_velocity());
  s.set_mass_flux(statistics.mean_mass_flux());
  s.set_mass_flux_z0(statistics.mean_mass_flux_z0());
  s.set_mass_flux_z0_sigma(statistics.std_mass_flux_z0());
  s.set_jammed(statistics.jammed());
  if (const auto jam_time = statistics.jam_time()) s.set_jam_time(*jam_time);
  s.set_stopped_early(outcome.stopped_by_observer);
  s.mutable_effects()->Add(description.effects.begin(), description.effects.end());
  s.mutable_startup_effects()->Add(description.startup_effects.begin(), description.startup_effects.end());
  s.set_timestep(derived.timestep);
  s.set_timestep_rule(derived.timestep_rule);
  s.set_neighbor_rebuilds(sim.neighbor_rebuilds());
  s.mutable_derived()->Add(description.derived.begin(), description.derived.end());
  if (options.save_state) save_state(*options.save_state, scene.resolved, sim, options.origin);
  return s;
}

}  // namespace pipeflow::worker
