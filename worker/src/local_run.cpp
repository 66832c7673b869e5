#include "local_run.h"

#include <pwd.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>

#include "dem/errors.h"
#include "dem/measurements.h"
#include "identity/code_identity.h"
#include "runfile/h5md_writer.h"
#include "progress_bar.h"
#include "scene/scene_file.h"
#include "runfile/checkpoint.h"
#include "state_scene.h"
#include "thread_chooser.h"

namespace pipeflow::worker {

namespace {
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point begun) { return std::chrono::duration<double>(Clock::now() - begun).count(); }

// Adds the wall time of its scope to `total`.
class ScopeTime {
 public:
  explicit ScopeTime(double& total) : total_(total) {}
  ~ScopeTime() { total_ += seconds(); }
  ScopeTime(const ScopeTime&) = delete;
  ScopeTime& operator=(const ScopeTime&) = delete;
  double seconds() const { return seconds_since(begun_); }

 private:
  double& total_;
  const Clock::time_point begun_ = Clock::now();
};

// An observer whose calls add their wall time to `spent`: with the pause points, the run's time outside
// the core's steps.
class TimedObserver : public dem::Observer {
 public:
  TimedObserver(dem::Observer& observer, double& spent) : observer_(observer), spent_(spent) {}
  std::int64_t interval() const override { return observer_.interval(); }
  void start(const dem::Simulation& sim) override {
    const ScopeTime timed(spent_);
    observer_.start(sim);
  }
  bool observe(const dem::Simulation& sim) override {
    const ScopeTime timed(spent_);
    return observer_.observe(sim);
  }
  void finish(const dem::Simulation& sim) override {
    const ScopeTime timed(spent_);
    observer_.finish(sim);
  }

 private:
  dem::Observer& observer_;
  double& spent_;
};

// Steps between observations `interval` seconds apart (at least one); 0 stays 0 (start and end only).
std::int64_t steps_between(double interval, double timestep) {
  return interval > 0 ? std::max<std::int64_t>(1, std::llround(interval / timestep)) : 0;
}

// Who ran it, for h5md/author/name: $PIPEFLOW_AUTHOR, else the full name the system knows the user by
// (passwd's GECOS), else the user name (passwd's, then $USER).
std::string run_author() {
  const auto variable = [](const char* name) -> std::string {
    const char* value = std::getenv(name);
    return value != nullptr ? value : "";
  };
  if (std::string author = variable("PIPEFLOW_AUTHOR"); !author.empty()) return author;
  if (const passwd* user = ::getpwuid(::getuid()); user != nullptr) {
    const std::string gecos = user->pw_gecos != nullptr ? user->pw_gecos : "";
    if (std::string name = gecos.substr(0, gecos.find(',')); !name.empty()) return name;  // "Full Name,room,..."
    if (user->pw_name != nullptr && *user->pw_name != '\0') return user->pw_name;
  }
  if (std::string user = variable("USER"); !user.empty()) return user;
  return "unknown";
}

runfile::RunDescription describe(const scene::PreparedScene& scene) {
  runfile::RunDescription d;
  d.author = run_author();
  if (const char* email = std::getenv("PIPEFLOW_AUTHOR_EMAIL"); email != nullptr) d.author_email = email;
  d.code_identity = code_identity();
  d.scene_resolved = scene::print_scene(scene.resolved);
  // A scene that gives every value, as a saved state does, prints the same twice; 2,300 bodies take 10 ms.
  // Compared as bytes: MessageDifferencer took 6 ms of it back.
  const bool defaults_applied = scene.given.SerializeAsString() != scene.resolved.SerializeAsString();
  d.scene_given = defaults_applied ? scene::print_scene(scene.given) : d.scene_resolved;
  d.scene_json = scene::print_scene_json(scene.resolved);
  d.derived = scene::derived_values(scene.derived);
  d.effects = dem::Effects::for_scene(scene.spec, scene.derived.wall).names();
  if (scene.derived.startup_steps > 0)
    d.startup_effects = dem::Effects::for_scene(scene.spec, scene.derived.startup_wall).names();
  return d;
}

// Counts the samples and hands each with the statistics to a RunMonitor, if any.
class MonitorSink : public dem::SampleSink {
 public:
  MonitorSink(RunMonitor* monitor, const dem::FlowStatistics& statistics, std::uint64_t samples)
      : monitor_(monitor), statistics_(statistics), samples_(samples) {}
  bool on_sample(const dem::FlowSample& sample) override {
    const std::uint64_t index = samples_++;
    return monitor_ == nullptr || monitor_->on_sample(index, sample, statistics_);
  }
  std::uint64_t samples() const { return samples_; }

 private:
  RunMonitor* monitor_;
  const dem::FlowStatistics& statistics_;
  std::uint64_t samples_;
};

// The checkpoint's scene and code must be the run's: another scene's state, or one that other code
// wrote, would not continue the same trajectory.
void check_checkpoint(const std::filesystem::path& checkpoint, const scene::PreparedScene& scene) {
  const runfile::CheckpointInfo info = runfile::read_checkpoint_info(checkpoint);
  if (info.code != code_identity())
    throw runfile::CheckpointError(checkpoint.string() + " was written by pipeflow code " + info.code +
                                   ", this is code " + std::string(code_identity()) +
                                   ": it would not continue the same trajectory");
  if (info.scene_resolved != scene::print_scene(scene.resolved))
    throw runfile::CheckpointError(checkpoint.string() + " is a checkpoint of another scene");
}
}  // namespace


std::filesystem::path partial_output_path(const std::filesystem::path& output) {
  return runfile::H5mdWriter::partial_path_for(output);
}

int useful_threads(int threads, std::size_t bodies) {
  return static_cast<int>(std::clamp<std::size_t>(bodies / kMinBodiesPerThread, 1, std::max(threads, 1)));
}

std::optional<v1::RunSummary> run_local(const scene::PreparedScene& scene, const LocalRunOptions& options) {
  std::optional<runfile::RunCheckpoint> resumed;
  if (options.resume) {
    check_checkpoint(*options.resume, scene);
    resumed = runfile::resume_from(*options.resume, partial_output_path(options.output));
  }
  // The core places the particles here and refuses a fill it cannot place: a bad scene.
  std::optional<dem::Simulation> constructed;
  try {
    if (resumed) constructed.emplace(scene.spec, scene.derived, std::move(resumed->simulation));
    else constructed.emplace(scene.spec, scene.derived);
  } catch (const dem::ConfigError& e) {
    if (resumed) throw runfile::CheckpointError(options.resume->string() + ": " + e.what());
    throw scene::SceneError("particles", e.what());
  }
  dem::Simulation& sim = *constructed;
  sim.set_threads(useful_threads(options.threads, sim.size()));
  const dem::Derived& derived = sim.derived();
  const runfile::RunDescription description = describe(scene);

  const std::int64_t snapshot_steps = steps_between(scene.spec.snapshot_interval, derived.timestep);
  const std::int64_t sample_steps = steps_between(scene.spec.sample_interval, derived.timestep);
  std::optional<runfile::H5mdWriter> opened;
  if (resumed) opened.emplace(options.output, sim, snapshot_steps, resumed->writer);
  else opened.emplace(options.output, sim, description, snapshot_steps, sample_steps);
  runfile::H5mdWriter& writer = *opened;
  // Without gravity nothing drives a flow, so a still packing is not a jam.
  dem::FlowStatistics statistics(derived.settle_time, scene.spec.jam, /*detect_jams=*/scene.spec.gravity != 0);
  dem::EnergyGuard energy_guard;
  MonitorSink monitor(options.monitor, statistics, resumed ? resumed->samples : 0);
  // The writer first, so that the file holds the sample on which the energy guard stops a run.
  dem::FlowSampler sampler(sample_steps, derived.slabs,
                           {&writer, &energy_guard, &statistics, &monitor});
  if (resumed) {
    statistics.restore(resumed->statistics);
    energy_guard.restore(resumed->energy_guard);
    sampler.restore(std::move(resumed->sampler));
  }
  std::optional<ProgressBar> progress;
  double outside_core = resumed ? resumed->wall_time_outside_core : 0;  // s, the observers' and pause points'
  std::vector<TimedObserver> timed{{sampler, outside_core}, {writer, outside_core}};
  if (options.log != nullptr) timed.emplace_back(progress.emplace(*options.log, options.interactive, sim), outside_core);
  std::vector<dem::Observer*> observers;
  for (TimedObserver& observer : timed) observers.push_back(&observer);

  const double earlier_wall_time = resumed ? resumed->wall_time : 0;
  const Clock::time_point started = Clock::now();
  auto wall_time = [&] { return earlier_wall_time + seconds_since(started); };
  dem::RunControl control;
  control.resumed = resumed.has_value();
  // Between blocks the run may go over from its team to a smaller one and back (thread_chooser.h).
  ThreadChooser chooser(sim.threads());
  Clock::time_point block_started = Clock::now();
  double outside_before_block = outside_core;
  std::int64_t block_first_step = sim.step();
  if (options.pauses != nullptr) {
    control.pause_every = kPauseEvery;
    control.at_pause_point = [&](const dem::Simulation& at) {
      const Clock::time_point now = Clock::now();
      const double core_seconds =
          std::chrono::duration<double>(now - block_started).count() - (outside_core - outside_before_block);
      chooser.ran(static_cast<double>(at.step() - block_first_step) * static_cast<double>(at.size()), core_seconds);
      sim.set_threads(chooser.threads());
      block_started = now;
      outside_before_block = outside_core;
      block_first_step = at.step();
      const ScopeTime pausing(outside_core);
      const RunPauses::Action action = options.pauses->at_pause_point(at);
      if (action == RunPauses::Action::go_on) return true;
      const Clock::time_point writing = Clock::now();
      writer.flush();
      const runfile::RunCheckpoint state{at.save_state(),  sampler.state(),  energy_guard.state(),
                                         statistics.state(), writer.state(), monitor.samples(),
                                         wall_time(),        outside_core + pausing.seconds()};
      const std::uintmax_t bytes =
          runfile::write_checkpoint(options.checkpoint, writer.partial_path(), state, std::string(code_identity()),
                                    at.time());
      options.pauses->checkpoint_written(at, {bytes, seconds_since(writing)});
      return action == RunPauses::Action::checkpoint;
    };
  }
  dem::RunOutcome outcome;
  try {
    outcome = dem::run(sim, observers, control);
  } catch (const dem::InstabilityError&) {
    writer.finish(sim);  // the state that failed, for inspection
    if (options.log != nullptr)
      *options.log << "\nthe data written so far is in " << writer.partial_path().string() << '\n';
    throw;
  }
  if (outcome.paused) {
    const std::filesystem::path partial = writer.partial_path();
    opened.reset();
    std::filesystem::remove(partial);  // the checkpoint holds all of it
    return std::nullopt;
  }
  const double total_wall_time = wall_time();
  writer.commit();

  v1::RunSummary s;
  s.set_particles(sim.size());
  s.set_steps(sim.step());
  s.set_simulated_time(sim.time());
  s.set_wall_time(total_wall_time);
  s.set_wall_time_outside_core(outside_core);
  s.set_threads(static_cast<std::uint32_t>(chooser.team()));
  s.set_particle_steps_per_second(total_wall_time > 0 ? static_cast<double>(s.particles()) *
                                                            static_cast<double>(s.steps()) / total_wall_time
                                                      : 0);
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
  if (options.save_scene) save_state_scene(*options.save_scene, scene.resolved, sim, options.origin);
  return s;
}

}  // namespace pipeflow::worker
