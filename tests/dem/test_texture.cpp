// Texture geometry against docs/physics.md §8: bead counts, positions and the equal-volume diameter.
#include <gtest/gtest.h>

#include <cmath>

#include "dem/texture.h"

namespace pipeflow::dem {
namespace {

TextureSpec texture(TextureKind kind, double wavelength) {
  TextureSpec t;
  t.kind = kind;
  t.wavelength = wavelength;
  return t;
}

struct HelixCase {
  double diameter, wavelength;
  std::size_t beads;
  double adjusted_diameter;
};

class Helix : public ::testing::TestWithParam<HelixCase> {};

TEST_P(Helix, CountAndEqualVolumeDiameterMatchTheTable) {
  const HelixCase c = GetParam();
  const WallGeometry wall = make_wall(texture(TextureKind::helix, c.wavelength), c.diameter, 1.0, 1);
  EXPECT_EQ(wall.beads.size(), c.beads);
  EXPECT_NEAR(wall.diameter, c.adjusted_diameter, 0.00001e-3);
  EXPECT_NEAR(wall.bead_diameter, 0.1 * c.diameter, 1e-15);
}

INSTANTIATE_TEST_SUITE_P(Table, Helix,
                         ::testing::Values(HelixCase{3.0e-3, 0.023, 1913, 3.00287e-3},
                                           HelixCase{4.2e-3, 1.0, 44, 4.20013e-3},
                                           HelixCase{4.2e-3, 0.05, 880, 4.20259e-3},
                                           HelixCase{4.2e-3, 0.025, 1760, 4.20517e-3},
                                           HelixCase{4.2e-3, 0.0125, 3520, 4.21034e-3},
                                           HelixCase{4.2e-3, 0.00625, 7040, 4.22065e-3}));

TEST(Helix, BeadsClimbAlongTheWall) {
  const WallGeometry wall = make_wall(texture(TextureKind::helix, 0.025), 4.2e-3, 1.0, 1);
  for (std::size_t k = 0; k < wall.beads.size(); k += 37) {
    const Eigen::Vector3d& b = wall.beads[k];
    EXPECT_NEAR(std::hypot(b.x(), b.y()), 0.5 * wall.diameter, 1e-15);
    EXPECT_NEAR(b.z(), k * 0.025 / 44, 1e-15);
    const double angle = 2 * M_PI * static_cast<double>(k) / 44;
    EXPECT_NEAR(b.x(), 0.5 * wall.diameter * std::cos(angle), 1e-15);
    EXPECT_NEAR(b.y(), 0.5 * wall.diameter * std::sin(angle), 1e-15);
  }
  EXPECT_TRUE(wall.periodic);
  EXPECT_FALSE(make_wall(texture(TextureKind::helix, 0.023), 3e-3, 1.0, 1).periodic);
}

TEST(OtherTextures, WholeRingsAndTheHelixBudgetForRandomAndLine) {
  const WallGeometry rings = make_wall(texture(TextureKind::rings, 0.023), 3e-3, 1.0, 1);
  EXPECT_EQ(rings.beads.size(), 43u * 44u);  // 43 whole rings in 1 m, 44 beads each
  for (std::size_t k = 0; k < rings.beads.size(); ++k)
    EXPECT_NEAR(rings.beads[k].z(), (k / 44) * 0.023, 1e-15);

  const WallGeometry random = make_wall(texture(TextureKind::random, 0.023), 3e-3, 1.0, 7);
  EXPECT_EQ(random.beads.size(), 1913u);
  double mean_z = 0;
  for (const auto& b : random.beads) {
    EXPECT_NEAR(std::hypot(b.x(), b.y()), 0.5 * random.diameter, 1e-15);
    EXPECT_GE(b.z(), 0);
    EXPECT_LT(b.z(), 1.0);
    mean_z += b.z() / random.beads.size();
  }
  EXPECT_NEAR(mean_z, 0.5, 4 * std::sqrt(1.0 / 12 / 1913));  // four standard errors of a uniform mean
  // The same seed gives the same beads; another seed others.
  EXPECT_EQ(make_wall(texture(TextureKind::random, 0.023), 3e-3, 1.0, 7).beads, random.beads);
  EXPECT_NE(make_wall(texture(TextureKind::random, 0.023), 3e-3, 1.0, 8).beads, random.beads);

  const WallGeometry line = make_wall(texture(TextureKind::line, 0.023), 3e-3, 1.0, 1);
  EXPECT_EQ(line.beads.size(), 1913u);
  EXPECT_NEAR(line.beads[1].z() - line.beads[0].z(), 1.0 / 1913, 1e-15);
  EXPECT_NEAR(line.beads[5].y(), 0, 1e-15);
  EXPECT_NEAR(line.diameter, 3.00287e-3, 0.00001e-3);
}

TEST(Texture, NoneLeavesThePipeAlone) {
  const WallGeometry wall = make_wall(TextureSpec{}, 4.2e-3, 1.0, 1);
  EXPECT_TRUE(wall.beads.empty());
  EXPECT_EQ(wall.diameter, 4.2e-3);
}

}  // namespace
}  // namespace pipeflow::dem
