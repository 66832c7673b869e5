#include "dem/texture.h"

#include <cmath>
#include <numbers>

#include "dem/random.h"

namespace pipeflow::dem {

namespace {
constexpr double kTwoPi = 2.0 * std::numbers::pi;

bool is_whole(double x) { return std::abs(x - std::round(x)) < 1e-9 * std::max(1.0, x); }
// Whole repeats of the texture in the pipe length, counting a length within rounding of a whole
// multiple as whole.
long whole_count(double x) { return is_whole(x) ? std::lround(x) : static_cast<long>(std::floor(x)); }
}  // namespace

WallGeometry make_wall(const TextureSpec& t, double diameter, double length, std::uint64_t seed) {
  WallGeometry wall;
  wall.diameter = diameter;
  if (t.kind == TextureKind::none) return wall;

  struct Site {
    double angle, z;
  };
  std::vector<Site> sites;
  const int per_wavelength = t.beads_per_wavelength;
  const double wavelengths = length / t.wavelength;
  switch (t.kind) {
    case TextureKind::helix: {
      // N_b = n_s L / lambda beads climbing lambda / n_s each; periodic only for a whole number of turns.
      const long count = whole_count(per_wavelength * wavelengths);
      for (long k = 0; k < count; ++k)
        sites.push_back({t.start_angle + kTwoPi * k / per_wavelength, k * t.wavelength / per_wavelength});
      wall.periodic = is_whole(wavelengths);
      break;
    }
    case TextureKind::rings: {
      const long rings = whole_count(wavelengths);
      for (long r = 0; r < rings; ++r)
        for (int k = 0; k < per_wavelength; ++k)
          sites.push_back({t.start_angle + kTwoPi * k / per_wavelength, r * t.wavelength});
      wall.periodic = is_whole(wavelengths);
      break;
    }
    case TextureKind::random: {
      const long count = std::lround(per_wavelength * wavelengths);
      Random random(seed, RandomStream::texture);
      for (long k = 0; k < count; ++k) {
        const double angle = random.uniform(0, kTwoPi);
        sites.push_back({angle, random.uniform(0, length)});
      }
      break;
    }
    case TextureKind::line: {
      const long count = std::lround(per_wavelength * wavelengths);
      for (long k = 0; k < count; ++k) sites.push_back({t.start_angle, k * length / count});
      break;
    }
    case TextureKind::none:
      break;
  }

  wall.bead_diameter = t.bead_diameter_ratio * diameter;
  // Half of each bead lies inside: keep the inner volume pi D^2 L / 4 (docs/physics.md §8).
  const double ds = wall.bead_diameter;
  wall.diameter = std::sqrt(diameter * diameter + sites.size() * ds * ds * ds / (3.0 * length));
  const double radius = 0.5 * wall.diameter;
  wall.beads.reserve(sites.size());
  for (const Site& s : sites)
    wall.beads.emplace_back(radius * std::cos(s.angle), radius * std::sin(s.angle), s.z);
  return wall;
}

}  // namespace pipeflow::dem
