#pragma once
// Validation of a scene at the boundary: every field with a range is checked and every problem is
// collected, so a user sees all of them at once.
#include <vector>

#include "dem/simulation.h"
#include "pipeflow/v1/scene.pb.h"
#include "scene/scene_error.h"

namespace pipeflow::scene {

// Random close packing: no sphere packing can be filled beyond it at random.
inline constexpr double kMaxFillFraction = 0.64;

// Problems of the scene as given (after overrides): structure (exactly one of ..., required fields),
// NaN or Inf anywhere, and the range of every field. `resolved` is with_defaults(given).
std::vector<SceneProblem> find_problems(const v1::Scene& given, const v1::Scene& resolved);

// Problems that need the core's derived values: the timestep (given or default) against the stable limit
// derived.max_timestep, the number of steps, intervals shorter than a step, a texture that yields no
// beads, explicit bodies overlapping the beads they start among.
std::vector<SceneProblem> find_derived_problems(const v1::Scene& resolved, const dem::Derived& derived,
                                                double timestep);

}  // namespace pipeflow::scene
