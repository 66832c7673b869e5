#pragma once
// The state of one run behind Simulation's pointer: bodies, contacts, the wall and the kernel in use.
// Internal to the core; the kernels (dem/contact_kernels.h, dem/integration.h) work on it.
#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "dem/bead_grid.h"
#include "dem/contact_params.h"
#include "dem/neighbor_list.h"
#include "dem/saved_state.h"
#include "dem/simulation.h"
#include "dem/team.h"
#include "dem/texture.h"

namespace pipeflow::dem {

class Kernel;

// The sizes the overlap tests need. The kernels copy them into locals, so that their writes to
// forces (doubles too) cannot force the compiler to reload them.
struct Geometry {
  double length = 0, radius = 0, wall_radius = 0, bead_radius = 0, skin = 0;
};

// Bodies are handed to threads in chunks of this many. Sums over bodies (the neighbour list's drift,
// gravity's work) are summed within each chunk and then chunk by chunk, so that the number of threads
// changes no bit of a run (dem/team.h).
inline constexpr std::size_t kChunkBodies = 64;

// The largest overlap seen and its body; of equal overlaps the lowest body, so that the order in which
// a team's threads see them does not matter.
struct LargestOverlap {
  double xi = 0;  // m
  long body = -1;
  void add(long i, double overlap) {
    if (overlap > xi || (overlap == xi && i < body)) {
      xi = overlap;
      body = i;
    }
  }
};

// The largest overlap of one thread's contacts at a force evaluation, on a cache line of its own. Since
// LargestOverlap's verdict depends on no order, the team's is the largest of its threads'.
struct alignas(64) ThreadOverlap {
  LargestOverlap largest;
};

// A chunk's part of a drift: its bodies' displacements checked for the neighbour list, and their sum of
// v, for gravity's work.
struct ChunkDrift {
  NeighborList::DriftCheck check;
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
};

// One thread's part of a drift: its verdict, on a cache line of its own, since after the drift every
// thread reads the threads' verdicts rather than every chunk's check (README Threads); and its chunks'
// results on their way out to SimulationState::chunk_drift (dem/integration.h), kept from step to step:
// constructed on the stack at every drift, the batch took 4 % of a 230-sphere run.
struct alignas(64) ThreadDrift {
  static constexpr std::size_t kBatch = 32;  // chunks
  NeighborList::DriftVerdict verdict;
  alignas(64) std::array<ChunkDrift, kBatch> batch;
};

// A body's contact with the wall or a bead whose law waits in a FixedBatch, to be computed beside
// another (dem/lanes.h).
struct FixedContact {
  int body;
  Eigen::Vector3d* shear;
  double xi;
  Eigen::Vector3d n;
};

// The contacts of one kind with fixed partners of a few chunks' bodies, in the order of the bodies, and
// their forces (the force and the torque on the body) once computed. A thread's own, on cache lines of
// its own: its vectors' ends change with every contact.
struct alignas(64) FixedBatch {
  std::vector<FixedContact> contacts;
  std::vector<PairForce> forces;
  void clear() { contacts.clear(); }
};

// A copy of per-body values in the scene's order of the bodies, made when asked for and kept until the
// state changes, for the accessors.
template <class T>
class InSceneOrder {
 public:
  const std::vector<T>& of(const std::vector<T>& values, const std::vector<int>& id) const {
    if (!valid_) {
      copy_.resize(values.size());
      for (std::size_t k = 0; k < values.size(); ++k) copy_[id[k]] = values[k];
      valid_ = true;
    }
    return copy_;
  }
  void invalidate() { valid_ = false; }

 private:
  mutable std::vector<T> copy_;
  mutable bool valid_ = false;
};

struct SimulationState {
  // The bodies are kept in the order of the neighbour grid's cells, sorted again at every list build
  // (NeighborList::spatial_order): body k of these arrays is body id[k] of the scene, the order in
  // which the Simulation shows them.
  std::vector<Eigen::Vector3d> x, v, w, f, t;
  std::vector<int> id;
  // Between calls to advance() v and w are the leapfrog's half-step velocities and f, t the forces
  // not yet applied for the second half kick, so that where a run is cut into calls (the observers'
  // intervals) does not change its trajectory even by rounding. Observers see synchronised copies.
  bool half_step = false;
  mutable bool synchronised_valid = false;
  mutable std::vector<Eigen::Vector3d> v_synchronised, w_synchronised;  // in the scene's order
  InSceneOrder<Eigen::Vector3d> x_shown, f_shown, t_shown;
  InSceneOrder<int> image_shown;
  std::vector<int> image;
  Geometry geometry;
  double inv_mass = 0, inv_inertia = 0, mass = 0, inertia = 0;
  double dt = 0;
  Eigen::Vector3d gravity = Eigen::Vector3d::Zero();  // m/s^2
  double overlap_limit = 0;  // m
  ContactParams pp, pw, pb;
  WallGeometry wall;
  BeadGrid beads;
  NeighborList neighbors;
  // Of the build under way: body build_order[k] becomes body k; empty where the bodies keep their places.
  std::vector<int> build_order;
  std::vector<WallContact> wall_contacts;
  std::vector<BeadList> bead_lists;
  // Per thread: the bead list being replaced, reused between rebuilds.
  std::vector<std::vector<NeighborList::Entry>> bead_scratch;
  std::vector<FixedBatch> wall_batches, bead_batches;  // per thread
  int threads = 1;
  TeamPlan team;  // for more than one thread
  Meeting meeting;
  std::vector<ThreadOverlap> thread_overlaps;  // per thread
  std::vector<ChunkDrift> chunk_drift;
  std::vector<ThreadDrift> thread_drifts;  // per thread
  Effects effects;
  std::unique_ptr<Kernel> kernel;
  std::int64_t step = 0;
  double gravity_displacement = 0;  // sum over bodies and steps of g.v dt: gravity's work / m
  double max_xi = 0;
  long max_xi_body = -1;

  double time() const { return step * dt; }
  std::size_t chunks() const { return std::max<std::size_t>(1, (x.size() + kChunkBodies - 1) / kChunkBodies); }
  // The bodies of a chunk: chunk_begin(chunk) .. chunk_end(chunk) - 1.
  int chunk_begin(std::size_t chunk) const { return static_cast<int>(chunk * kChunkBodies); }
  int chunk_end(std::size_t chunk) const { return static_cast<int>(std::min(x.size(), (chunk + 1) * kChunkBodies)); }
  // Sorts the bodies in space and rebuilds the neighbour list, and a team's plan with it; size_scratch()
  // sizes what the loops keep per chunk and thread. A team builds in parts (dem/integration.h): it
  // begins with sort_for_build(), which sorts the bodies into the grid's cells once for the build into
  // build_order; where that order is new (renumbering()), renumber_bodies() on one thread while another
  // renumbers the list's pairs (NeighborList::reorder); then the parts, and list_built(), which follows
  // every build: the scratch sized, a team's plan made.
  void build_neighbors();
  void sort_for_build(std::size_t parts);
  bool renumbering() const { return !build_order.empty(); }
  void renumber_bodies();
  void list_built();
  // The scene's number of the body in place k, or -1 for none (k < 0).
  long scene_body(long k) const { return k < 0 ? -1 : id[k]; }
  // After the bodies moved or were renumbered: the copies in the scene's order are stale.
  void changed() {
    synchronised_valid = false;
    x_shown.invalidate();
    f_shown.invalidate();
    t_shown.invalidate();
    image_shown.invalidate();
  }
  void size_scratch();
};

// The constants of contacts with the beads of `wall` (none without beads): derive() reports them for
// the scene's walls, and Simulation::set_wall() uses them for the wall it sets.
ContactParams bead_params(const SceneSpec& scene, const Derived& d, const WallGeometry& wall);

}  // namespace pipeflow::dem
