#include "dem/placement.h"

#include <cmath>
#include <numbers>
#include <string>

#include "dem/bead_grid.h"
#include "dem/cell_grid.h"
#include "dem/errors.h"
#include "dem/random.h"

namespace pipeflow::dem {

std::vector<BodyState> place_randomly(std::size_t count, double radius, const WallGeometry& wall,
                                      double length, double radial_speed, std::uint64_t seed) {
  const double bead_radius = 0.5 * wall.bead_diameter;
  const double max_r = 0.5 * wall.diameter - radius;  // centres this close to the axis clear the wall
  if (max_r <= 0) throw ConfigError("the pipe is too narrow for a particle");
  const BeadGrid beads(wall.beads, length, radius + bead_radius);

  // A grid of cells at least one diameter wide: any overlapping sphere is in a neighbouring cell.
  const double contact = 2.0 * radius;
  const double cell = bounded_cell_size(2.0 * max_r, length, contact, count);
  const int nxy = std::max(1, static_cast<int>(std::ceil(2.0 * max_r / cell)));
  const int nz = std::max(1, static_cast<int>(std::floor(length / cell)));
  // Each cell's bodies as a linked list through two flat arrays (-1 ends it), not a vector per cell,
  // which took an allocation per cell and a pointer chase per probe.
  std::vector<int> cell_head(static_cast<std::size_t>(nxy) * nxy * nz, -1), next_in_cell;
  next_in_cell.reserve(count);
  auto cell_xy = [&](double c) { return std::clamp(static_cast<int>((c + max_r) / cell), 0, nxy - 1); };
  auto cell_z = [&](double z) { return std::clamp(static_cast<int>(z / length * nz), 0, nz - 1); };
  auto cell_of = [&](int x, int y, int z) { return (static_cast<std::size_t>(z) * nxy + y) * nxy + x; };

  std::vector<BodyState> bodies;
  bodies.reserve(count);
  Random random(seed, RandomStream::placement);
  constexpr int kAttemptsPerSphere = 20000;
  auto overlaps = [&](const Eigen::Vector3d& p) {
    const int cx = cell_xy(p.x()), cy = cell_xy(p.y()), cz = cell_z(p.z());
    for (int dz = -1; dz <= 1; ++dz)
      for (int iy = std::max(0, cy - 1); iy <= std::min(nxy - 1, cy + 1); ++iy)
        for (int ix = std::max(0, cx - 1); ix <= std::min(nxy - 1, cx + 1); ++ix)
          for (int other = cell_head[cell_of(ix, iy, (cz + dz + nz) % nz)]; other >= 0; other = next_in_cell[other]) {
            Eigen::Vector3d d = p - bodies[other].position;
            d.z() = wrap_axial(d.z(), length);
            if (d.squaredNorm() < contact * contact) return true;
          }
    bool touches_bead = false;
    beads.for_each_near(p.z(), [&](int, const Eigen::Vector3d& b) {
      Eigen::Vector3d d = p - b;
      d.z() = wrap_axial(d.z(), length);
      touches_bead = touches_bead || d.norm() < radius + bead_radius;
    });
    return touches_bead;
  };

  for (std::size_t k = 0; k < count; ++k) {
    bool placed = false;
    for (int attempt = 0; attempt < kAttemptsPerSphere && !placed; ++attempt) {
      // Uniform over the disc of allowed centres.
      const double r = max_r * std::sqrt(random.uniform());
      const double angle = random.uniform(0, 2.0 * std::numbers::pi);
      const Eigen::Vector3d p(r * std::cos(angle), r * std::sin(angle), random.uniform(0, length));
      if (overlaps(p)) continue;
      BodyState body;
      body.position = p;
      const Eigen::Vector3d radial = r > 0 ? Eigen::Vector3d(std::cos(angle), std::sin(angle), 0)
                                           : Eigen::Vector3d::UnitX();
      body.velocity = random.uniform(-radial_speed, radial_speed) * radial;
      int& head = cell_head[cell_of(cell_xy(p.x()), cell_xy(p.y()), cell_z(p.z()))];
      next_in_cell.push_back(head);
      head = static_cast<int>(k);
      bodies.push_back(body);
      placed = true;
    }
    if (!placed)
      throw ConfigError("could place only " + std::to_string(k) + " of " + std::to_string(count) +
                        " particles without overlap; lower the fill fraction or the count");
  }
  return bodies;
}

}  // namespace pipeflow::dem
