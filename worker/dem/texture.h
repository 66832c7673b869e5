#pragma once
// Wall textures: fixed beads with their centres on the pipe wall (docs/physics.md §8).
#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace pipeflow::dem {

enum class TextureKind { none, helix, rings, random, line };

struct TextureSpec {
  TextureKind kind = TextureKind::none;
  // m. Helix: pitch; rings: spacing (whole rings only: floor(L / lambda) rings of
  // beads_per_wavelength beads, 1892 at 23 mm in 1 m, against a helix's 1913); random and line: the
  // bead count of a helix of this wavelength, round(beads_per_wavelength L / lambda).
  double wavelength = 0;
  int beads_per_wavelength = 44;
  double bead_diameter_ratio = 0.1;  // ds / D (nominal D)
  double start_angle = 0;            // rad
};

struct WallGeometry {
  double diameter = 0;  // m: D', the wall diameter, enlarged for the equal inner volume
  double bead_diameter = 0;  // m: ds (0 without a texture)
  std::vector<Eigen::Vector3d> beads;  // bead centres, on the wall, z in [0, length)
  bool periodic = true;  // false when the texture does not repeat with the pipe length (a seam at z = 0)
};

// Beads of the texture for a pipe of nominal diameter D and length L, and D' with
// D'^2 = D^2 + N_b ds^3 / (3 L). Random positions are drawn from seed.
WallGeometry make_wall(const TextureSpec& texture, double diameter, double length, std::uint64_t seed);

}  // namespace pipeflow::dem
