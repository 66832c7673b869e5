// Setting up a run, switching its wall, and what it reports about its state.
#include "dem/simulation.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "dem/errors.h"
#include "dem/kernel.h"
#include "dem/placement.h"
#include "dem/simulation_state.h"

namespace pipeflow::dem {

using Eigen::Vector3d;

Simulation::Simulation(const SceneSpec& scene, Derived derived, std::optional<Effects> effects_override)
    : scene_(scene), derived_(std::move(derived)), effects_override_(effects_override),
      state_(std::make_unique<SimulationState>()) {
  set_constants();
  SimulationState& s = *state_;
  const Derived& d = derived_;
  const std::vector<BodyState> bodies =
      scene.bodies.empty() ? place_randomly(scene.count, d.particle_radius, d.startup_wall, scene.pipe_length,
                                            scene.radial_speed, scene.seed)
                           : scene.bodies;
  for (const BodyState& b : bodies) {
    Vector3d p = b.position;
    p.z() -= scene.pipe_length * std::floor(p.z() / scene.pipe_length);
    if (p.z() >= scene.pipe_length) p.z() = 0;  // -tiny + L rounds to L
    s.x.push_back(p);
    s.v.push_back(b.velocity);
    s.w.push_back(b.angular_velocity);
  }
  const std::size_t n = s.x.size();
  s.f.assign(n, Vector3d::Zero());
  s.t.assign(n, Vector3d::Zero());
  s.image.assign(n, 0);
  s.id.resize(n);
  std::iota(s.id.begin(), s.id.end(), 0);
  s.wall_contacts.assign(n, WallContact{});
  s.bead_lists.assign(n, BeadList{});
  set_wall(d.startup_wall);
}

Simulation::Simulation(const SceneSpec& scene, Derived derived, SavedState saved)
    : scene_(scene), derived_(std::move(derived)), state_(std::make_unique<SimulationState>()) {
  if (!fits_scene(saved))
    throw ConfigError("the saved state (" + std::to_string(saved.x.size()) + " bodies at step " +
                      std::to_string(saved.step) + ") does not fit the scene (" + std::to_string(derived_.particles) +
                      " bodies, " + std::to_string(derived_.total_steps) + " steps)");
  set_constants();
  SimulationState& s = *state_;
  install_wall(saved.final_wall ? derived_.wall : derived_.startup_wall);
  s.x = std::move(saved.x);
  s.v = std::move(saved.v);
  s.w = std::move(saved.w);
  s.f = std::move(saved.f);
  s.t = std::move(saved.t);
  s.image = std::move(saved.image);
  s.id = std::move(saved.id);
  if (s.id.empty()) {  // a state saved before the bodies were sorted: in the scene's order
    s.id.resize(s.x.size());
    std::iota(s.id.begin(), s.id.end(), 0);
  }
  s.half_step = saved.half_step;
  s.neighbors.restore(std::move(saved.neighbors));
  s.wall_contacts = std::move(saved.wall_contacts);
  s.bead_lists = std::move(saved.bead_lists);
  s.step = saved.step;
  s.gravity_displacement = saved.gravity_displacement;
  s.max_xi = saved.max_xi;
  s.max_xi_body = saved.max_xi_body;
}

Simulation::~Simulation() = default;

namespace {
bool is_permutation_of_bodies(const std::vector<int>& id) {
  std::vector<bool> seen(id.size(), false);
  for (int k : id) {
    if (k < 0 || static_cast<std::size_t>(k) >= id.size() || seen[k]) return false;
    seen[k] = true;
  }
  return true;
}
}  // namespace

bool Simulation::fits_scene(const SavedState& saved) const {
  const std::size_t n = saved.x.size();
  const auto fits = [n](std::size_t size) { return size == n; };
  if (n != derived_.particles || !fits(saved.v.size()) || !fits(saved.w.size()) || !fits(saved.f.size()) ||
      !fits(saved.t.size()) || !fits(saved.image.size()) || !fits(saved.wall_contacts.size()) ||
      !fits(saved.bead_lists.size()) || !fits(saved.neighbors.reference.size()) ||
      saved.neighbors.offsets.size() != n + 1 || saved.step < 0 || saved.step > derived_.total_steps ||
      !(saved.id.empty() || (fits(saved.id.size()) && is_permutation_of_bodies(saved.id))))
    return false;
  // Indices that the loops follow without checks.
  const std::vector<int>& offsets = saved.neighbors.offsets;
  if (offsets.front() != 0 || offsets.back() != static_cast<int>(saved.neighbors.entries.size()) ||
      !std::is_sorted(offsets.begin(), offsets.end()))
    return false;
  // Each pair listed under its first body: a team sums the pairs in that order.
  for (std::size_t i = 0; i < n; ++i)
    for (int k = offsets[i]; k < offsets[i + 1]; ++k)
      if (saved.neighbors.entries[k].j <= static_cast<int>(i) || saved.neighbors.entries[k].j >= static_cast<int>(n))
        return false;
  const std::size_t beads = (saved.final_wall ? derived_.wall : derived_.startup_wall).beads.size();
  for (const BeadList& list : saved.bead_lists)
    for (const NeighborList::Entry& e : list.entries)
      if (e.j < 0 || static_cast<std::size_t>(e.j) >= beads) return false;
  return true;
}

SavedState Simulation::save_state() const {
  const SimulationState& s = *state_;
  SavedState saved;
  saved.step = s.step;
  saved.final_wall = derived_.startup_steps == 0 || s.step >= derived_.startup_steps;
  saved.half_step = s.half_step;
  saved.x = s.x;
  saved.v = s.v;
  saved.w = s.w;
  saved.f = s.f;
  saved.t = s.t;
  saved.image = s.image;
  saved.id = s.id;
  saved.neighbors = s.neighbors.state();
  saved.wall_contacts = s.wall_contacts;
  saved.bead_lists = s.bead_lists;
  saved.gravity_displacement = s.gravity_displacement;
  saved.max_xi = s.max_xi;
  saved.max_xi_body = s.max_xi_body;
  return saved;
}

void Simulation::set_constants() {
  SimulationState& s = *state_;
  const Derived& d = derived_;
  s.geometry.radius = d.particle_radius;
  s.geometry.length = scene_.pipe_length;
  s.geometry.skin = scene_.neighbor_skin * scene_.particle_diameter;
  s.mass = d.particle_mass;
  s.inertia = d.particle_inertia;
  s.inv_mass = 1.0 / d.particle_mass;
  s.inv_inertia = 1.0 / d.particle_inertia;
  s.dt = d.timestep;
  s.gravity = scene_.gravity * scene_.gravity_direction.normalized();
  s.overlap_limit = scene_.max_overlap * d.particle_radius;
  s.pp = d.particle_particle;
  s.pw = d.particle_wall;
}

void Simulation::install_wall(const WallGeometry& wall) {
  SimulationState& s = *state_;
  s.changed();
  s.wall = wall;
  Geometry& g = s.geometry;
  g.wall_radius = 0.5 * wall.diameter;
  g.bead_radius = 0.5 * wall.bead_diameter;
  s.beads = BeadGrid(wall.beads, g.length, g.radius + g.bead_radius + g.skin);
  s.pb = bead_params(scene_, derived_, wall);
  s.effects = effects_override_.value_or(Effects::for_scene(scene_, wall));
  s.kernel = make_kernel(s.effects);
  s.neighbors.configure(g.wall_radius, g.length, 2.0 * g.radius, g.skin);
}

void Simulation::set_wall(const WallGeometry& wall) {
  SimulationState& s = *state_;
  // The pending half kick belongs to the forces of the old wall.
  if (s.kernel) s.kernel->synchronise(s);
  install_wall(wall);
  for (BeadList& list : s.bead_lists) list = BeadList{};  // bead k of another texture is another bead
  s.build_neighbors();
  s.kernel->compute_forces(s, 0.0);
}

namespace {
// values[k] becomes values[order[k]], through `scratch` (same type, any content).
template <class T>
void permute(std::vector<T>& values, const std::vector<int>& order, std::vector<T>& scratch) {
  scratch.resize(values.size());
  for (std::size_t k = 0; k < order.size(); ++k) scratch[k] = std::move(values[order[k]]);
  values.swap(scratch);
}
}  // namespace

void SimulationState::sort_for_build(std::size_t parts) { build_order = neighbors.begin_build(x, parts); }

void SimulationState::renumber_bodies() {
  const std::vector<int>& order = build_order;
  std::vector<Vector3d> vectors;
  for (std::vector<Vector3d>* values : {&x, &v, &w, &f, &t}) permute(*values, order, vectors);
  std::vector<int> ints;
  permute(image, order, ints);
  permute(id, order, ints);
  std::vector<WallContact> walls;
  permute(wall_contacts, order, walls);
  std::vector<BeadList> lists;
  permute(bead_lists, order, lists);
  changed();
}

void SimulationState::build_neighbors() {
  sort_for_build(1);
  if (renumbering()) {
    renumber_bodies();
    neighbors.reorder(build_order);
  }
  neighbors.build_part(x, 0, 0, x.size());
  neighbors.end_build(x, image);
  list_built();
}

void SimulationState::list_built() {
  build_order.clear();  // renumbered; its capacity serves the next build
  size_scratch();
  if (threads > 1) team.plan(*this);
}

void SimulationState::size_scratch() {
  thread_overlaps.resize(static_cast<std::size_t>(threads));
  chunk_drift.resize(chunks());
  thread_drifts.resize(static_cast<std::size_t>(threads));
  bead_scratch.resize(threads);
  wall_batches.resize(threads);
  bead_batches.resize(threads);
}

void Simulation::set_threads(int threads) {
  if (threads < 1) throw ConfigError("threads is " + std::to_string(threads) + ": at least 1");
  state_->threads = threads;
}
int Simulation::threads() const { return state_->threads; }

const Effects& Simulation::effects() const { return state_->effects; }
const WallGeometry& Simulation::wall() const { return state_->wall; }
std::size_t Simulation::size() const { return state_->x.size(); }
std::int64_t Simulation::step() const { return state_->step; }
double Simulation::time() const { return state_->time(); }
const std::vector<Vector3d>& Simulation::positions() const { return state_->x_shown.of(state_->x, state_->id); }
const std::vector<Vector3d>& Simulation::velocities() const {
  if (!state_->synchronised_valid) state_->kernel->synchronised_velocities(*state_);
  return state_->v_synchronised;
}
const std::vector<Vector3d>& Simulation::angular_velocities() const {
  if (!state_->synchronised_valid) state_->kernel->synchronised_velocities(*state_);
  return state_->w_synchronised;
}
const std::vector<int>& Simulation::images() const { return state_->image_shown.of(state_->image, state_->id); }
const std::vector<Vector3d>& Simulation::forces() const { return state_->f_shown.of(state_->f, state_->id); }
const std::vector<Vector3d>& Simulation::torques() const { return state_->t_shown.of(state_->t, state_->id); }
double Simulation::max_overlap() const { return state_->max_xi / state_->geometry.radius; }
std::int64_t Simulation::neighbor_rebuilds() const { return state_->neighbors.builds(); }

double Simulation::kinetic_energy_translational() const {
  double sum = 0;
  for (const Vector3d& v : velocities()) sum += v.squaredNorm();
  return 0.5 * state_->mass * sum;
}

double Simulation::kinetic_energy_rotational() const {
  double sum = 0;
  for (const Vector3d& w : angular_velocities()) sum += w.squaredNorm();
  return 0.5 * state_->inertia * sum;
}

double Simulation::elastic_energy() const { return state_->kernel->elastic_energy(*state_); }

double Simulation::gravity_work() const {
  return state_->mass * state_->gravity_displacement;
}

void Simulation::advance(std::int64_t steps) { state_->kernel->advance(*state_, steps); }

}  // namespace pipeflow::dem
