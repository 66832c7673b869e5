#pragma once
// The checks that stop a run which has become numerically unstable (InstabilityError). They run every
// step; the paths that word the error are out of line. Internal to the core.
#include "dem/neighbor_list.h"
#include "dem/simulation_state.h"

namespace pipeflow::dem {

[[noreturn]] void throw_overlap_beyond_limit(const SimulationState& s);
[[noreturn]] void throw_position_not_finite(const SimulationState& s);

// After a force evaluation: an overlap beyond scene.max_overlap.
inline void check_overlap(const SimulationState& s) {
  if (s.max_xi > s.overlap_limit) throw_overlap_beyond_limit(s);
}

// After a drift: a NaN or Inf position, which the drift check's sum carries.
inline void check_positions(const SimulationState& s, const NeighborList::DriftCheck& drift) {
  if (!drift.finite()) throw_position_not_finite(s);
}

}  // namespace pipeflow::dem
