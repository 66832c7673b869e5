#pragma once
// The limits the core enforces on a scene: derive() refuses a scene outside them with a ConfigError.
// This header depends on nothing, so that a validator outside the core can check a scene against the
// same numbers before it reaches the core.

namespace pipeflow::dem::limits {

// The timestep is at most T_col(1 m/s) / kMinStepsPerCollision of the stiffest contact type, and
// timestep_fraction lies in (0, 1 / kMinStepsPerCollision]. The paper's accuracy rule is T_col/50; at
// T_col/30 velocity Verlet is still far from its stability limit (17 steps per contact at 10 m/s) and the
// restitution is within 1.2e-3 of the exact value at 1 and 10 m/s.
inline constexpr double kMinStepsPerCollision = 30;

// The overlap guard lies in (0, kMaxOverlapLimit] particle radii: an overlap of a whole radius is far
// outside the small-strain Hertz law, so a run that reaches it has failed and a looser guard hides that.
inline constexpr double kMaxOverlapLimit = 1;

// The neighbour skin lies in (0, kMaxNeighborSkin] particle diameters: a wider skin lists more pairs
// for no gain, and this bound keeps the cutoff d (1 + skin) within the minimum image (kMinPipeLength).
inline constexpr double kMaxNeighborSkin = 1;

// The pipe is at least kMinPipeLength particle diameters long: the pairs are found by the minimum image
// along the periodic axis, which needs half the length to reach the largest cutoff, d (1 + skin).
inline constexpr double kMinPipeLength = 2 * (1 + kMaxNeighborSkin);

// The pipe diameter exceeds kMinPipeDiameter particle diameters: a sphere must fit inside.
inline constexpr double kMinPipeDiameter = 1;

// The Poisson ratio lies in the open interval (kMinPoissonRatio, kMaxPoissonRatio): an isotropic
// elastic solid with finite shear and bulk moduli (the contact stiffnesses use both).
inline constexpr double kMinPoissonRatio = -1;
inline constexpr double kMaxPoissonRatio = 0.5;

// The restitution lies in (0, kMaxRestitution]: above 1 a collision creates energy, and no finite
// damping constant stops a collision dead (e = 0).
inline constexpr double kMaxRestitution = 1;
// Damping calibrated from the equation of motion (every combination of damping and clip but the
// viscoelastic one with the clip, which has the Padé approximant) reaches restitutions down to this:
// below it the contact lasts ever longer and, without the clip, stops dead at a finite damping.
inline constexpr double kMinCalibratedRestitution = 0.01;

// A scene has at most kMaxBodies particles, and a texture at most kMaxBodies beads: beyond it a run would
// not fit in memory, and a typo (a count with a digit too many, a wavelength in mm instead of m) should
// be an error, not an allocation failure.
inline constexpr double kMaxBodies = 1e7;

// A texture has at least kMinBeadsPerWavelength beads per wavelength.
inline constexpr int kMinBeadsPerWavelength = 1;

}  // namespace pipeflow::dem::limits
