#pragma once
// Random initial packing: spheres at non-overlapping positions inside the pipe (clear of the wall and
// the beads), with the paper's initial velocities.
#include <cstdint>
#include <vector>

#include "dem/scene_spec.h"
#include "dem/texture.h"

namespace pipeflow::dem {

// count spheres of the given radius in a pipe of that wall and length; radial velocity uniform in
// [-radial_speed, radial_speed], everything else at rest. Throws ConfigError when they don't fit.
std::vector<BodyState> place_randomly(std::size_t count, double radius, const WallGeometry& wall,
                                      double length, double radial_speed, std::uint64_t seed);

}  // namespace pipeflow::dem
