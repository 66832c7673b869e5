#pragma once
// The checks that stop a run which has become numerically unstable (InstabilityError), every step.
// Always inlined into the step loop: called out of line, they made GCC compile the contact loop with
// more spills (2 % more instructions per step). Internal to the core.
#include "dem/errors.h"
#include "dem/neighbor_list.h"
#include "dem/simulation_state.h"

namespace pipeflow::dem {

// After a force evaluation: an overlap beyond scene.max_overlap.
[[gnu::always_inline]] inline void check_overlap(const SimulationState& s) {
  if (s.max_xi > s.overlap_limit)
    throw InstabilityError(s.time(), s.scene_body(s.max_xi_body),
                           format_message("overlap of %.4g particle radii exceeds the limit (run.max_overlap); "
                                          "impacts are too fast for this timestep or the material too soft",
                                          s.max_xi / s.geometry.radius));
}

// After a drift: a NaN or Inf position, which the drift check's sum carries.
[[gnu::always_inline]] inline void check_positions(const SimulationState& s, const NeighborList::DriftCheck& drift) {
  if (!drift.finite()) throw InstabilityError(s.time(), s.scene_body(first_non_finite(s.x)), "position is NaN or infinite");
}

}  // namespace pipeflow::dem
