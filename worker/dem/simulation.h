#pragma once
// One DEM run of spheres in a periodic vertical pipe: state, derived constants and the time loop.
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "dem/contact_params.h"
#include "dem/observer.h"
#include "dem/saved_state.h"
#include "dem/scene_spec.h"
#include "dem/texture.h"

namespace pipeflow::dem {

// The physical effects a run computes. Chosen once per run (and again when the wall changes); each
// combination is its own compiled kernel, so no contact branches on them.
struct Effects {
  bool normal_damping = true;     // false when e = 1
  NormalDamping damping_model = NormalDamping::viscoelastic;
  bool normal_force_clip = true;  // f_n >= 0; off only with damping, the one part that can pull
  bool tangential = true;         // friction and rotation; false when mu = 0
  FrictionCap friction_cap = FrictionCap::total;
  bool beads = true;              // false without a texture
  bool gravity = true;            // false when g = 0

  // What the scene calls for on this wall.
  static Effects for_scene(const SceneSpec& scene, const WallGeometry& wall);
  // Names for the summary, e.g. "hertz", "damping:viscoelastic", "friction:cap_total", "rotation".
  std::vector<std::string> names() const;
  bool operator==(const Effects&) const = default;
};

// Everything the core derived from the scene, reported with the results.
struct Derived {
  std::size_t particles = 0;
  double particle_radius = 0;   // m
  double particle_mass = 0;     // kg
  double particle_inertia = 0;  // kg m^2
  double restitution_beta = 0;  // (m/s)^(-1/5); 0 unless viscoelastic
  ContactParams particle_particle, particle_wall, particle_bead;
  double collision_time = 0;    // s: eqn 5 at 1 m/s for the stiffest contact type
  double timestep = 0;          // s
  double max_timestep = 0;      // s: collision_time / 30
  std::string timestep_rule;    // how the timestep was chosen
  WallGeometry wall;            // after the startup (or throughout)
  WallGeometry startup_wall;    // during the startup
  std::int64_t total_steps = 0;
  std::int64_t startup_steps = 0;
  int slabs = 0;
  double settle_time = 0;       // s
  double neighbor_cutoff = 0;   // m: 2R + skin
};

// Derives the constants, checks what the core needs to run safely (ConfigError otherwise).
Derived derive(const SceneSpec& scene);

// All internal state behind one pointer, so that the state and the kernels (dem/simulation_state.h,
// dem/kernel.h) stay private to the core.
struct SimulationState;

class Simulation {
 public:
  // Places the particles (random filling or the scene's bodies) and builds the initial wall.
  // effects_override replaces Effects::for_scene (tests compare kernels with it).
  explicit Simulation(const SceneSpec& scene, std::optional<Effects> effects_override = {})
      : Simulation(scene, derive(scene), effects_override) {}
  // The same with derive(scene) given: a caller that derived the scene to check it (the worker's scene
  // preparation) passes the result on, so that a run derives once.
  Simulation(const SceneSpec& scene, Derived derived, std::optional<Effects> effects_override = {});
  // Continues a run from save_state() of a Simulation of the same scene (ConfigError when the state
  // does not fit the scene): what follows is bitwise what would have followed in that Simulation.
  Simulation(const SceneSpec& scene, Derived derived, SavedState saved);
  ~Simulation();
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  const SceneSpec& scene() const { return scene_; }
  const Derived& derived() const { return derived_; }
  const Effects& effects() const;
  const WallGeometry& wall() const;

  std::size_t size() const;
  std::int64_t step() const;
  double time() const;
  // Per body, in the scene's order (body k is the scene's k-th): copies of the core's state, which it
  // keeps sorted in space, made by a call after the state changed; a reference kept across advance()
  // shows the old step until the accessor is called again.
  const std::vector<Eigen::Vector3d>& positions() const;  // z wrapped into [0, L)
  const std::vector<Eigen::Vector3d>& velocities() const;
  const std::vector<Eigen::Vector3d>& angular_velocities() const;
  // Net number of times each body crossed z = 0 upwards (down: negative), so that the unwrapped z is
  // z + image L.
  const std::vector<int>& images() const;
  const std::vector<Eigen::Vector3d>& forces() const;   // contact forces at the current positions, N
  const std::vector<Eigen::Vector3d>& torques() const;  // N m (zero without friction)

  double kinetic_energy_translational() const;  // J
  double kinetic_energy_rotational() const;     // J
  double elastic_energy() const;                // J: the normal law's U(xi) over contacts, (2/5) rho_el xi^(5/2)
  double gravity_work() const;                  // J: work done by gravity since the start
  double max_overlap() const;                   // largest xi / R in the last force evaluation
  std::int64_t neighbor_rebuilds() const;

  SavedState save_state() const;

  // Threads that advance() runs on (1 unless set): the trajectory is the same to the bit for any number.
  void set_threads(int threads);
  int threads() const;

  // Advances by `steps` velocity-Verlet steps. Throws InstabilityError on NaN/Inf or an overlap beyond
  // scene.max_overlap.
  void advance(std::int64_t steps);
  // Replaces the wall (the end of the startup phase) and re-selects the kernel.
  void set_wall(const WallGeometry& wall);

 private:
  void set_constants();
  bool fits_scene(const SavedState& saved) const;
  // The wall's beads, contact constants, kernel and neighbour grid, without building anything.
  void install_wall(const WallGeometry& wall);

  SceneSpec scene_;
  Derived derived_;
  std::optional<Effects> effects_override_;
  std::unique_ptr<SimulationState> state_;
};

// Where a run may stop before its end to be continued later (checkpoints, preemption).
struct RunControl {
  // The Simulation was built from a saved state: the observers saw its step before it was saved, so
  // they are started but do not observe it again.
  bool resumed = false;
  // Steps between pause points; 0: no pause points but the observers' steps.
  std::int64_t pause_every = 0;
  // At every pause point and after every observation step, once the observers are done with it.
  // Returning false pauses the run there: it returns with the state as it is, without a last
  // observation and without the observers' finish(), ready for save_state().
  std::function<bool(const Simulation&)> at_pause_point;
};

struct RunOutcome {
  bool stopped_by_observer = false;  // e.g. jammed
  bool paused = false;               // RunControl::at_pause_point asked to stop
};

// Runs the simulation to the scene's duration: the startup phase, the switch of wall, and the
// observers at their intervals (and once at the start and at the end).
RunOutcome run(Simulation& sim, const std::vector<Observer*>& observers, const RunControl& control = {});

}  // namespace pipeflow::dem
