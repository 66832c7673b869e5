#include "dem/guards.h"

#include "dem/errors.h"

namespace pipeflow::dem {

void throw_overlap_beyond_limit(const SimulationState& s) {
  throw InstabilityError(s.time(), s.max_xi_body,
                         format_message("overlap of %.4g particle radii exceeds the limit (run.max_overlap); "
                                        "impacts are too fast for this timestep or the material too soft",
                                        s.max_xi / s.geometry.radius));
}

void throw_position_not_finite(const SimulationState& s) {
  throw InstabilityError(s.time(), first_non_finite(s.x), "position is NaN or infinite");
}

}  // namespace pipeflow::dem
