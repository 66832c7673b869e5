// The Verlet list finds every pair a brute-force O(N^2) pass finds: across the periodic seam, near the
// wall, and while the packing falls as a whole.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>

#include "dem/bead_grid.h"
#include "dem/cell_grid.h"
#include "dem/contact_laws.h"
#include "dem/neighbor_list.h"
#include "dem/placement.h"
#include "dem/random.h"
#include "scenes.h"

namespace pipeflow::dem {
namespace {

using testing::kRadius;
constexpr double kLength = 0.02, kPipeRadius = 2.4e-3;

// Random centres in the pipe, allowed to overlap each other and the wall by up to 0.3 R, with a third
// of them crowded at the seam.
std::vector<BodyState> crowded_bodies(int count, std::uint64_t seed) {
  Random random(seed, RandomStream::placement);
  std::vector<BodyState> bodies;
  while (static_cast<int>(bodies.size()) < count) {
    const double r = (kPipeRadius - 0.7 * kRadius) * std::sqrt(random.uniform());
    const double angle = random.uniform(0, 2 * M_PI);
    const double z = bodies.size() % 3 == 0 ? std::fmod(kLength + random.uniform(-2e-3, 2e-3), kLength)
                                            : random.uniform(0, kLength);
    const Eigen::Vector3d p(r * std::cos(angle), r * std::sin(angle), z);
    bool acceptable = true;
    for (const BodyState& b : bodies) {
      Eigen::Vector3d d = p - b.position;
      d.z() = wrap_axial(d.z(), kLength);
      acceptable = acceptable && d.norm() > 1.7 * kRadius;
    }
    if (!acceptable) continue;
    bodies.push_back(testing::body(p, {random.uniform(-1, 1), random.uniform(-1, 1), random.uniform(-1, 1)},
                                   {random.uniform(-1e3, 1e3), random.uniform(-1e3, 1e3), random.uniform(-1e3, 1e3)}));
  }
  return bodies;
}

std::vector<Eigen::Vector3d> positions(const std::vector<BodyState>& bodies) {
  std::vector<Eigen::Vector3d> x;
  for (const BodyState& b : bodies) x.push_back(b.position);
  return x;
}

std::set<std::pair<int, int>> brute_force_pairs(const std::vector<Eigen::Vector3d>& x, double distance,
                                                double length = kLength) {
  std::set<std::pair<int, int>> pairs;
  for (int i = 0; i < static_cast<int>(x.size()); ++i)
    for (int j = i + 1; j < static_cast<int>(x.size()); ++j) {
      Eigen::Vector3d d = x[i] - x[j];
      d.z() = wrap_axial(d.z(), length);
      if (d.norm() < distance) pairs.insert({i, j});
    }
  return pairs;
}

std::set<std::pair<int, int>> listed_pairs(const NeighborList& list) {
  std::set<std::pair<int, int>> pairs;
  for (int i = 0; i < static_cast<int>(list.size()); ++i)
    for (int k = list.begin(i); k < list.begin(i + 1); ++k) pairs.insert({i, list.entries()[k].j});
  return pairs;
}

constexpr double kSkin = 0.3 * 2 * kRadius;

// In any order of the bodies, and in the grid's order, where the build skips the candidates before each body.
TEST(NeighborList, ListsExactlyThePairsWithinTheCutoff) {
  const std::vector<Eigen::Vector3d> unsorted = positions(crowded_bodies(120, 1));
  NeighborList list;
  list.configure(kPipeRadius, kLength, 2 * kRadius, kSkin);
  std::vector<Eigen::Vector3d> sorted;
  for (const int k : list.spatial_order(unsorted)) sorted.push_back(unsorted[k]);
  ASSERT_NE(sorted, unsorted);
  for (const auto& x : {unsorted, sorted}) {
    list.build(x, std::vector<int>(x.size(), 0));
    const auto expected = brute_force_pairs(x, 2 * kRadius + kSkin);
    EXPECT_EQ(listed_pairs(list), expected);
    int across_seam = 0;
    for (auto [i, j] : expected) across_seam += std::abs(x[i].z() - x[j].z()) > 0.5 * kLength;
    EXPECT_GT(across_seam, 5);  // the case really crosses the seam
  }
}

// A team builds the list in parts (dem/integration.h): any cut of the bodies gives the same list, histories
// included, as one build; parts of no body too.
TEST(NeighborList, ABuildInPartsIsTheWholeBuild) {
  const std::vector<Eigen::Vector3d> x = positions(crowded_bodies(120, 1));
  const std::vector<int> images(x.size(), 0);
  NeighborList whole, in_parts;
  for (NeighborList* list : {&whole, &in_parts}) {
    list->configure(kPipeRadius, kLength, 2 * kRadius, kSkin);
    list->build(x, images);
    for (int k = 0; k < static_cast<int>(list->entries().size()); k += 3) list->entries()[k].touching = true;
    for (int k = 0; k < static_cast<int>(list->entries().size()); ++k) list->entries()[k].shear.x() = k;
  }
  std::vector<Eigen::Vector3d> moved = x;
  for (std::size_t i = 0; i < moved.size(); ++i) moved[i].x() += (i % 5) * 0.05 * kSkin;
  whole.build(moved, images);
  const std::size_t n = moved.size(), cuts[] = {0, 0, 17, n / 2, n};
  in_parts.begin_build(moved, 4);
  for (std::size_t part = 0; part < 4; ++part) in_parts.build_part(moved, part, cuts[part], cuts[part + 1]);
  in_parts.end_build(moved, images);
  ASSERT_EQ(in_parts.entries().size(), whole.entries().size());
  EXPECT_EQ(in_parts.builds(), whole.builds());
  int kept = 0;
  for (std::size_t i = 0; i <= n; ++i) ASSERT_EQ(in_parts.begin(i), whole.begin(i)) << "body " << i;
  for (std::size_t k = 0; k < whole.entries().size(); ++k) {
    const NeighborList::Entry &a = in_parts.entries()[k], &b = whole.entries()[k];
    ASSERT_EQ(a.j, b.j) << "entry " << k;
    ASSERT_EQ(a.touching, b.touching) << "entry " << k;
    ASSERT_EQ(a.shear, b.shear) << "entry " << k;
    kept += a.touching;
  }
  EXPECT_GT(kept, 10);  // histories were carried over, in both
}

TEST(NeighborList, ABodyFlungFarAwayBelongsToTheOutermostCell) {
  // Its cell index does not fit an int: clamped before the conversion (UBSan: float-cast-overflow).
  std::vector<Eigen::Vector3d> x = {{0, 0, 0.005}, {kRadius, 0, 0.005}, {1e30, -1e30, 1e30}};
  NeighborList list;
  list.configure(kPipeRadius, kLength, 2 * kRadius, kSkin);
  list.build(x, std::vector<int>(x.size(), 0));
  EXPECT_EQ(listed_pairs(list), (std::set<std::pair<int, int>>{{0, 1}}));
}

TEST(NeighborList, CommonDriftNeedsNoRebuildAndMissesNoContact) {
  std::vector<Eigen::Vector3d> x = positions(crowded_bodies(120, 2));
  std::vector<int> images(x.size(), 0);
  NeighborList list;
  list.configure(kPipeRadius, kLength, 2 * kRadius, kSkin);
  list.build(x, images);
  // A fall of ten skins as a whole in 100 steps, checked every step as the time loop does, with
  // individual jitter that ends just under half the skin.
  Random random(9, RandomStream::placement);
  std::vector<Eigen::Vector3d> jitter;
  for (std::size_t i = 0; i < x.size(); ++i)
    jitter.push_back(Eigen::Vector3d(random.uniform(-1, 1), random.uniform(-1, 1), random.uniform(-1, 1)).normalized());
  for (int step = 0; step < 100; ++step) {
    for (std::size_t i = 0; i < x.size(); ++i) {
      x[i] += Eigen::Vector3d(0, 0, -0.1 * kSkin) + 0.0045 * kSkin * jitter[i];
      const double wraps = std::floor(x[i].z() / kLength);
      x[i].z() -= kLength * wraps;
      images[i] += static_cast<int>(wraps);
    }
    ASSERT_FALSE(list.check(x, images).rebuild) << "step " << step;
  }
  const auto listed = listed_pairs(list);
  const auto touching = brute_force_pairs(x, 2 * kRadius);
  EXPECT_GT(touching.size(), 20u);  // the check below has contacts to find
  for (auto pair : touching) EXPECT_TRUE(listed.count(pair)) << pair.first << "-" << pair.second;

  x[7] += Eigen::Vector3d(0.6 * kSkin, 0, 0);
  EXPECT_TRUE(list.check(x, images).rebuild);
}

TEST(NeighborList, RebuildsOnceABodyHasMovedHalfTheSkinFromTheDrift) {
  // Two bodies approaching each other by half the skin each close the whole skin: the list must be
  // rebuilt by then, and not before, or the skin is wasted.
  const std::vector<Eigen::Vector3d> x = positions(crowded_bodies(120, 2));
  const std::vector<int> images(x.size(), 0);
  auto rebuild_after_moving_one = [&](double distance) {
    NeighborList list;
    list.configure(kPipeRadius, kLength, 2 * kRadius, kSkin);
    list.build(x, images);
    std::vector<Eigen::Vector3d> moved = x;
    moved[7] += Eigen::Vector3d(0, distance, 0);  // the drift follows by 1/120 of it
    return list.check(moved, images).rebuild;
  };
  EXPECT_FALSE(rebuild_after_moving_one(0.49 * kSkin));
  EXPECT_TRUE(rebuild_after_moving_one(0.52 * kSkin));
}

TEST(NeighborList, ReportsANonFiniteBody) {
  std::vector<Eigen::Vector3d> x = positions(crowded_bodies(20, 3));
  NeighborList list;
  list.configure(kPipeRadius, kLength, 2 * kRadius, kSkin);
  list.build(x, std::vector<int>(x.size(), 0));
  x[11].y() = std::nan("");
  EXPECT_EQ(list.check(x, std::vector<int>(x.size(), 0)).non_finite_body, 11);
}

TEST(NeighborList, ForcesEqualABruteForcePass) {
  SceneSpec s;
  s.pipe_diameter = 2 * kPipeRadius;
  s.pipe_length = kLength;
  s.duration = 1;
  s.gravity = 0;
  s.bodies = crowded_bodies(120, 4);
  Simulation sim(s);  // forces at t = 0, with no tangential history yet
  const Derived& d = sim.derived();

  std::vector<Eigen::Vector3d> expected(sim.size(), Eigen::Vector3d::Zero());
  const auto& x = sim.positions();
  const auto& v = sim.velocities();
  const auto& w = sim.angular_velocities();
  int pair_contacts = 0, wall_contacts = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    for (std::size_t j = i + 1; j < x.size(); ++j) {
      Eigen::Vector3d dx = x[i] - x[j];
      dx.z() = wrap_axial(dx.z(), kLength);
      const double xi = 2 * kRadius - dx.norm();
      if (xi <= 0) continue;
      ++pair_contacts;
      Eigen::Vector3d shear = Eigen::Vector3d::Zero();
      const Eigen::Vector3d n = dx.normalized();
      const auto c = contact_force<ViscoelasticDamping, CapOnTotal>(d.particle_particle, n, xi, v[i] - v[j],
                                                                    (kRadius - 0.5 * xi) * (w[i] + w[j]), shear, 0);
      expected[i] += c.total;
      expected[j] -= c.total;
    }
    const double r = std::hypot(x[i].x(), x[i].y());
    const double xi = r + kRadius - kPipeRadius;
    if (xi > 0) {
      ++wall_contacts;
      Eigen::Vector3d shear = Eigen::Vector3d::Zero();
      const Eigen::Vector3d n(-x[i].x() / r, -x[i].y() / r, 0);
      expected[i] += contact_force<ViscoelasticDamping, CapOnTotal>(d.particle_wall, n, xi, v[i],
                                                                    (kRadius - 0.5 * xi) * w[i], shear, 0)
                         .total;
    }
  }
  EXPECT_GT(pair_contacts, 20);
  EXPECT_GT(wall_contacts, 10);
  for (std::size_t i = 0; i < x.size(); ++i)
    EXPECT_LT((sim.forces()[i] - expected[i]).norm(), 1e-12 * (1 + expected[i].norm())) << "body " << i;
}

TEST(NeighborList, PackingFallingAt90MetersPerSecondNeedsNoExtraRebuilds) {
  // A frictional cluster clear of the wall, once at rest and once falling at 90 m/s through the seam
  // many times: the same relative motion, the same rebuilds (Galilean invariance along the axis).
  SceneSpec s;
  s.pipe_diameter = 0.02;
  s.pipe_length = kLength;
  s.duration = 1;
  s.gravity = 0;
  Random random(5, RandomStream::placement);
  while (s.bodies.size() < 60) {
    const Eigen::Vector3d p(random.uniform(-2e-3, 2e-3), random.uniform(-2e-3, 2e-3), random.uniform(0, kLength));
    bool clear = true;
    for (const BodyState& b : s.bodies) {
      Eigen::Vector3d d = p - b.position;
      d.z() = wrap_axial(d.z(), kLength);
      clear = clear && d.norm() > 2.05 * kRadius;
    }
    if (clear) s.bodies.push_back(testing::body(p, {random.uniform(-0.3, 0.3), random.uniform(-0.3, 0.3), random.uniform(-0.3, 0.3)}));
  }
  SceneSpec falling = s;
  for (BodyState& b : falling.bodies) b.velocity.z() -= 90.0;
  Simulation rest(s), fall(falling);
  rest.advance(5000);  // 3 ms: 0.27 m of fall, 13 passes through the seam
  fall.advance(5000);
  // Rounding may move a rebuild by a step, never add many.
  EXPECT_NEAR(static_cast<double>(fall.neighbor_rebuilds()), static_cast<double>(rest.neighbor_rebuilds()), 2);
  EXPECT_LT(fall.neighbor_rebuilds(), 50);
  for (std::size_t i = 0; i < s.bodies.size(); ++i) {
    Eigen::Vector3d d = fall.positions()[i] - rest.positions()[i];
    d.z() = std::remainder(d.z() + 90.0 * fall.time(), kLength);
    EXPECT_LT(d.norm(), 1e-9) << "body " << i;
  }
}

TEST(NeighborList, TheSkinChangesTheWorkNotTheTrajectory) {
  // A frictional packing in a helix: with a thin skin the lists (pairs and beads) are rebuilt often,
  // with a thick one rarely; every contact must be found either way, with its history intact.
  SceneSpec s;
  s.pipe_diameter = 3.6e-3;
  s.pipe_length = kLength;
  s.count = 60;
  s.radial_speed = 0.5;
  s.duration = 1;
  s.texture.kind = TextureKind::helix;
  s.texture.wavelength = 0.01;
  SceneSpec thin = s, thick = s;
  thin.neighbor_skin = 0.02;
  thick.neighbor_skin = 1.0;
  Simulation a(thin), b(thick);
  // Compared every 100 steps, so that the contacts of the whole run are checked, not only the last.
  int touching = 0;  // bodies in contact, summed over the comparisons
  for (int chunk = 0; chunk < 40; ++chunk) {
    a.advance(100);
    b.advance(100);
    double largest_force = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
      largest_force = std::max(largest_force, a.forces()[i].norm());
      touching += a.forces()[i].norm() > 0;
    }
    for (std::size_t i = 0; i < a.size(); ++i) {
      ASSERT_LT((a.positions()[i] - b.positions()[i]).norm(), 1e-12) << "body " << i << ", chunk " << chunk;
      ASSERT_LE((a.forces()[i] - b.forces()[i]).norm(), 1e-9 * largest_force) << "body " << i << ", chunk " << chunk;
      ASSERT_LE((a.torques()[i] - b.torques()[i]).norm(), 1e-9 * largest_force * kRadius)
          << "body " << i << ", chunk " << chunk;
    }
  }
  EXPECT_GE(touching, 100);  // the comparisons see contacts (272 bodies in contact over the 40)
  EXPECT_GE(b.neighbor_rebuilds(), 1);
  EXPECT_GT(a.neighbor_rebuilds(), 5 * b.neighbor_rebuilds());
}

TEST(NeighborList, SortingTheBodiesInSpaceKeepsEachTouchingPairsHistory) {
  std::vector<Eigen::Vector3d> x = positions(crowded_bodies(120, 3));
  const std::vector<int> images(x.size(), 0);
  NeighborList list;
  list.configure(kPipeRadius, kLength, 2 * kRadius, kSkin);
  list.build(x, images);
  // Every other pair touches, with a shear that names it.
  std::map<std::pair<int, int>, Eigen::Vector3d> histories;
  for (int i = 0; i < static_cast<int>(list.size()); ++i)
    for (int k = list.begin(i); k < list.begin(i + 1); k += 2) {
      NeighborList::Entry& e = list.entries()[k];
      e.touching = true;
      e.shear = Eigen::Vector3d(i, e.j, 1) * 1e-6;
      histories[{i, e.j}] = e.shear;
    }
  // How far apart in memory a pair's bodies lie: the median, as pairs across the seam stay far apart.
  auto median_spread = [](std::vector<int> spreads) {
    std::nth_element(spreads.begin(), spreads.begin() + spreads.size() / 2, spreads.end());
    return spreads[spreads.size() / 2];
  };
  std::vector<int> spreads;
  for (auto [i, j] : listed_pairs(list)) spreads.push_back(j - i);
  const int spread_before = median_spread(spreads);
  spreads.clear();

  const std::vector<int> order = list.spatial_order(x);
  ASSERT_FALSE(std::is_sorted(order.begin(), order.end())) << "random bodies are not in the grid's order";
  std::vector<Eigen::Vector3d> sorted;
  for (int old : order) sorted.push_back(x[old]);
  list.reorder(order);
  list.build(sorted, images);

  EXPECT_EQ(listed_pairs(list), brute_force_pairs(sorted, 2 * kRadius + kSkin));
  std::size_t kept = 0;
  for (int a = 0; a < static_cast<int>(list.size()); ++a)
    for (int k = list.begin(a); k < list.begin(a + 1); ++k) {
      const NeighborList::Entry& e = list.entries()[k];
      spreads.push_back(e.j - a);
      const int i = order[a], j = order[e.j];
      const auto same = histories.find({i, j}), swapped = histories.find({j, i});
      if (same != histories.end()) {
        EXPECT_TRUE(e.touching);
        EXPECT_EQ(e.shear, same->second) << "pair " << i << ", " << j;
        ++kept;
      } else if (swapped != histories.end()) {
        EXPECT_TRUE(e.touching);
        EXPECT_EQ(e.shear, -swapped->second) << "pair " << j << ", " << i << " seen from " << i;
        ++kept;
      } else {
        EXPECT_FALSE(e.touching);
      }
    }
  EXPECT_EQ(kept, histories.size());
  // What the sorting is for: a pair's bodies lie near in memory.
  EXPECT_LT(median_spread(spreads), 0.5 * spread_before) << "before: " << spread_before;
}

TEST(Simulation, ShowsTheBodiesInTheScenesOrderWhileKeepingThemSortedInSpace) {
  // Bodies on the axis from the top of the pipe down, the grid's order reversed, moving up through
  // the seam at one speed and sideways at two, so that the lists are rebuilt and the bodies re-sorted.
  std::vector<BodyState> bodies;
  for (int k = 0; k < 10; ++k)
    bodies.push_back(testing::body({0, 0, 0.0195 - 1.9e-3 * k}, {k % 2 ? 0.1 : -0.1, 0, 1}));
  const SceneSpec scene = testing::open_space(bodies);
  Simulation sim(scene);
  const std::vector<int> first_order = sim.save_state().id;
  EXPECT_FALSE(std::is_sorted(first_order.begin(), first_order.end()));
  for (std::size_t k = 0; k < bodies.size(); ++k) EXPECT_EQ(sim.positions()[k], bodies[k].position);

  sim.advance(20000);
  const double t = sim.time();
  EXPECT_NE(sim.save_state().id, first_order) << "crossing the seam re-sorts them";
  EXPECT_GT(sim.neighbor_rebuilds(), 2);
  for (std::size_t k = 0; k < bodies.size(); ++k) {
    const Eigen::Vector3d unwrapped = bodies[k].position + t * bodies[k].velocity;
    const int image = static_cast<int>(std::floor(unwrapped.z() / scene.pipe_length));
    EXPECT_EQ(sim.images()[k], image) << "body " << k;
    EXPECT_LT((sim.positions()[k] + Eigen::Vector3d(0, 0, image * scene.pipe_length) - unwrapped).norm(), 1e-12)
        << "body " << k;
    EXPECT_EQ(sim.velocities()[k], bodies[k].velocity) << "body " << k;
    EXPECT_EQ(sim.forces()[k], Eigen::Vector3d::Zero()) << "body " << k;
  }
}

// A few bodies in a pipe of Df = 5000 (the paper's widest is 4): the grids take cells by the bodies'
// number, not the pipe's volume (else some 1e9 cells, whose count overflowed an int).
constexpr double kWidePipeRadius = 2500 * 2 * kRadius, kWidePipeLength = 100 * 2 * kRadius;

TEST(CellGrid, AnOrdinaryPackingKeepsCellsOfTheCutoff) {
  // Df = 4, L = 833 d at Vf = 0.15: the paper's default pipe, whose grid (and work) must not change.
  const double d = 2 * kRadius, cutoff = 1.3 * d;
  EXPECT_EQ(bounded_cell_size(4 * d, 833 * d, cutoff, 2000), cutoff);
}

TEST(CellGrid, SparseBodiesInAWidePipeTakeCellsByTheirNumber) {
  const double cell = bounded_cell_size(2 * kWidePipeRadius, kWidePipeLength, 2 * kRadius, 100);
  const double across = cells_across(2 * kWidePipeRadius, cell);
  EXPECT_GT(cell, 2 * kRadius);
  EXPECT_LE(across * across * layers_along(kWidePipeLength, cell), std::max(kMinCells, 100 * kCellsPerBody));
  // A long, narrow pipe: one cell across, so the length alone must give way.
  const double long_cell = bounded_cell_size(2 * kRadius, 1e12 * kRadius, 2 * kRadius, 10);
  EXPECT_LE(layers_along(1e12 * kRadius, long_cell), kMinCells);
}

TEST(NeighborList, SparseBodiesInAWidePipeNeedFewCellsAndMissNoPair) {
  // 60 pairs closer than the cutoff, spread over the wide pipe, some across the seam.
  Random random(5, RandomStream::placement);
  std::vector<Eigen::Vector3d> x;
  for (int k = 0; k < 60; ++k) {
    const double r = (kWidePipeRadius - 3 * kRadius) * std::sqrt(random.uniform());
    const double angle = random.uniform(0, 2 * M_PI);
    const double z = k % 4 == 0 ? kWidePipeLength - 0.2 * kRadius : random.uniform(0, kWidePipeLength);
    const Eigen::Vector3d p(r * std::cos(angle), r * std::sin(angle), z);
    Eigen::Vector3d partner = p + 2.2 * kRadius * Eigen::Vector3d(random.uniform(-1, 1), random.uniform(-1, 1),
                                                                  random.uniform(-1, 1)).normalized();
    partner.z() = std::fmod(partner.z() + kWidePipeLength, kWidePipeLength);
    x.push_back(p);
    x.push_back(partner);
  }
  NeighborList list;
  list.configure(kWidePipeRadius, kWidePipeLength, 2 * kRadius, kSkin);
  list.build(x, std::vector<int>(x.size(), 0));
  EXPECT_LE(list.cells(), std::max(kMinCells, kCellsPerBody * x.size()));
  const auto expected = brute_force_pairs(x, 2 * kRadius + kSkin, kWidePipeLength);
  EXPECT_GE(expected.size(), 60u);
  EXPECT_EQ(listed_pairs(list), expected);
}

TEST(BeadGrid, AFewBeadsInALongPipeTakeBinsByTheirNumber) {
  // Ten beads over 1e9 reaches: binned by the reach, 4 GB of bins (and more than an int counts).
  const double reach = 2 * kRadius, length = 1e9 * reach;
  std::vector<Eigen::Vector3d> beads;
  for (int k = 0; k < 10; ++k) beads.emplace_back(kPipeRadius, 0, k * 0.1 * length);
  const BeadGrid grid(beads, length, reach);
  EXPECT_LE(grid.bins(), kMinCells);
  int near_first = 0;
  grid.for_each_near(0.5 * reach, [&](int id, const Eigen::Vector3d&) { near_first += id == 0; });
  EXPECT_EQ(near_first, 1);
}

TEST(Placement, PlacesAFewSpheresInAWidePipe) {
  WallGeometry wall;
  wall.diameter = 2 * kWidePipeRadius;
  const double length = 8 * 2 * kRadius;  // a grid one diameter wide: 2e8 cells of 24 bytes
  const std::vector<BodyState> bodies = place_randomly(100, kRadius, wall, length, 0.01, 1);
  ASSERT_EQ(bodies.size(), 100u);
  std::vector<Eigen::Vector3d> x;
  for (const BodyState& b : bodies) {
    EXPECT_LE(std::hypot(b.position.x(), b.position.y()), kWidePipeRadius - kRadius);
    x.push_back(b.position);
  }
  EXPECT_TRUE(brute_force_pairs(x, 2 * kRadius, length).empty());
}

}  // namespace
}  // namespace pipeflow::dem
