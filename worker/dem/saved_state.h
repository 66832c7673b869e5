#pragma once
// The state of a run at a step boundary beyond what its scene gives: Simulation::save_state() takes it,
// and a Simulation built from it continues the trajectory bit for bit (the same doubles, the same
// neighbour-list order, the same contact histories). There is no random state to keep: the seed is
// used up by the placement and the texture, which the scene gives again.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "dem/neighbor_list.h"

namespace pipeflow::dem {

struct WallContact {
  bool touching = false;
  Eigen::Vector3d shear = Eigen::Vector3d::Zero();
};

// The beads a body may touch while it stays within a skin of `reference`: beads are fixed, so each
// body's list is rebuilt on its own when that body has moved.
struct BeadList {
  bool valid = false;
  bool touching = false;  // some entry touched at the last force evaluation
  Eigen::Vector3d reference = Eigen::Vector3d::Zero();
  std::vector<NeighborList::Entry> entries;  // j is the bead's index
};

struct SavedState {
  std::int64_t step = 0;
  bool final_wall = false;  // the startup is over and the scene's wall is in place
  // Positions (z wrapped) and, when half_step, the leapfrog's half-step velocities with the forces of
  // the pending half kick (dem/integration.h).
  bool half_step = false;
  std::vector<Eigen::Vector3d> x, v, w, f, t;
  std::vector<int> image;
  // The scene's index of the body in each place of these arrays (the core keeps them sorted in space);
  // empty: the scene's order.
  std::vector<int> id;
  NeighborList::State neighbors;
  std::vector<WallContact> wall_contacts;
  std::vector<BeadList> bead_lists;
  double gravity_displacement = 0;  // gravity's work so far / m
  double max_xi = 0;
  long max_xi_body = -1;
};

}  // namespace pipeflow::dem
