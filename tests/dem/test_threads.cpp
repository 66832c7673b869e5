// Threads change no bit of a run: each body sums its forces in the order one thread does, whichever
// thread evaluates them, and sums over bodies are taken chunk by chunk (dem/team.h). Run with more
// threads than the machine has cores, which changes nothing either.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "dem/errors.h"
#include "dem/kernel.h"
#include "dem/simulation_state.h"
#include "dem/team.h"
#include "scenes.h"

namespace pipeflow::dem {
namespace {

// A dense, textured, rough packing of some hundred spheres, over several chunks of bodies: pairs,
// the wall and the beads all in contact, the neighbour list and the bead lists rebuilt on the way.
SceneSpec dense_helix_packing() {
  SceneSpec s;
  s.pipe_diameter = 3.5 * 1.2e-3;
  s.pipe_length = 0.1;
  s.count = 380;  // Vf = 0.25
  s.radial_speed = 0.5;
  s.duration = 1;
  s.texture.kind = TextureKind::helix;
  s.texture.wavelength = 0.025;
  return s;
}

void expect_same_state(const Simulation& a, const Simulation& b) {
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(a.step(), b.step());
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a.positions()[i], b.positions()[i]) << "body " << i << " at step " << a.step();
    ASSERT_EQ(a.velocities()[i], b.velocities()[i]) << "body " << i;
    ASSERT_EQ(a.angular_velocities()[i], b.angular_velocities()[i]) << "body " << i;
    ASSERT_EQ(a.forces()[i], b.forces()[i]) << "body " << i;
    ASSERT_EQ(a.torques()[i], b.torques()[i]) << "body " << i;
    ASSERT_EQ(a.images()[i], b.images()[i]) << "body " << i;
  }
  EXPECT_EQ(a.max_overlap(), b.max_overlap());
  EXPECT_EQ(a.gravity_work(), b.gravity_work());
  EXPECT_EQ(a.neighbor_rebuilds(), b.neighbor_rebuilds());
}

TEST(Threads, AnyNumberOfThreadsGivesTheSameTrajectoryToTheBit) {
  const SceneSpec scene = dense_helix_packing();
  Simulation serial(scene);
  ASSERT_GT(serial.size(), 4u * 64) << "several of the chunks of 64 bodies that threads share out";
  for (const int threads : {2, 3}) {
    Simulation threaded(scene);
    threaded.set_threads(threads);
    EXPECT_EQ(threaded.threads(), threads);
    Simulation reference(scene);
    for (int block = 0; block < 4; ++block) {
      reference.advance(1500);
      threaded.advance(1500);
      expect_same_state(reference, threaded);
      if (HasFatalFailure()) return;
    }
  }
  // Not a vacuous comparison: the run had contacts of every kind and rebuilt its lists.
  serial.advance(6000);
  EXPECT_GT(serial.max_overlap(), 0);
  EXPECT_GT(serial.elastic_energy(), 0);
  EXPECT_GT(serial.neighbor_rebuilds(), 2);
  double torque = 0;
  for (const auto& t : serial.torques()) torque += t.norm();
  EXPECT_GT(torque, 0);
}

TEST(Threads, AnInstabilityStopsTheRunAtTheSameStepAndBodyOnAnyNumberOfThreads) {
  // 300 m/s impacts, beyond any overlap limit; and a NaN velocity, caught by the drift pass.
  const SceneSpec impact = testing::open_space(
      {testing::body({0, 0, 0.01}), testing::body({-3e-3, 0, 0.01}, {150, 0, 0}),
       testing::body({3e-3, 0, 0.01}, {-150, 0, 0})});
  const SceneSpec not_finite =
      testing::open_space({testing::body({0, 0, 0.01}), testing::body({1e-3, 1e-3, 0.01}, {0, std::nan(""), 0})});
  for (const SceneSpec& scene : {impact, not_finite}) {
    const auto failure = [&](int threads) {
      Simulation sim(scene);
      sim.set_threads(threads);
      try {
        sim.advance(1000);
      } catch (const InstabilityError& e) {
        return std::pair(e.time(), e.body());
      }
      return std::pair(-1.0, -1L);
    };
    const auto serial = failure(1);
    EXPECT_GE(serial.first, 0) << "the run must fail";
    EXPECT_EQ(failure(3), serial);
  }
}

// Inside a caller's parallel region OpenMP gives a team one thread (nested regions are off here): the
// run goes on as one thread, with the same trajectory, rather than waiting for threads that never come.
TEST(Threads, ATeamGivenFewerThreadsRunsAsOneThread) {
  const SceneSpec scene = dense_helix_packing();
  Simulation reference(scene);
  reference.advance(1500);
  Simulation first(scene), second(scene);
  first.set_threads(2);
  second.set_threads(2);
  const int levels = omp_get_max_active_levels();
  omp_set_max_active_levels(1);
  int outer_threads = 0;
#pragma omp parallel num_threads(2)
  {
#pragma omp single
    outer_threads = omp_get_num_threads();
    (omp_get_thread_num() == 0 ? first : second).advance(1500);
  }
  omp_set_max_active_levels(levels);
  ASSERT_EQ(outer_threads, 2) << "two simulations at once, each asking for a team inside the region";
  expect_same_state(reference, first);
  expect_same_state(reference, second);
}

// A run that goes on as one thread inside a caller's parallel region after steps as a real team: the
// team's last drift left each thread's verdict, and a rebuild's largest deviation, on its line; the lone
// thread's verdicts must be its own alone, or it would rebuild at every step and leave the trajectory
// of one thread.
TEST(Threads, ALoneThreadAfterATeamTakesOnlyItsOwnDriftVerdict) {
  const SceneSpec scene = dense_helix_packing();
  Simulation sim(scene);
  sim.set_threads(2);
  const int levels = omp_get_max_active_levels();
  omp_set_max_active_levels(1);
  int rounds = 0;  // each ending in a rebuild by the team
  for (; rounds < 4 && sim.step() < 4000; ++rounds) {
    const std::int64_t builds = sim.neighbor_rebuilds();
    while (sim.neighbor_rebuilds() == builds && sim.step() < 4000) sim.advance(1);  // the team, up to a rebuild
    if (sim.neighbor_rebuilds() == builds) break;
#pragma omp parallel num_threads(2)
    if (omp_get_thread_num() == 0) sim.advance(200);  // alone
  }
  omp_set_max_active_levels(levels);
  ASSERT_EQ(rounds, 4) << "too few rebuilds by the team: the case checks little";
  Simulation reference(scene);
  reference.advance(sim.step());
  EXPECT_EQ(sim.neighbor_rebuilds(), reference.neighbor_rebuilds());
  expect_same_state(reference, sim);
}

// A run stopped by an overlap keeps the state of the evaluation that found it, not one drift later: the
// overlap of its bodies as they stand is the one reported.
TEST(Threads, AnOverlapFailureLeavesTheStateThatFailed) {
  const SceneSpec impact = testing::open_space(
      {testing::body({0, 0, 0.01}), testing::body({-3e-3, 0, 0.01}, {150, 0, 0}),
       testing::body({3e-3, 0, 0.01}, {-150, 0, 0})});
  for (const int threads : {1, 3}) {
    Simulation sim(impact);
    sim.set_threads(threads);
    EXPECT_THROW(sim.advance(1000), InstabilityError);
    double largest = 0;
    for (std::size_t i = 0; i < sim.size(); ++i)
      for (std::size_t j = i + 1; j < sim.size(); ++j)
        largest = std::max(largest, 2 * testing::kRadius - (sim.positions()[i] - sim.positions()[j]).norm());
    EXPECT_NEAR(largest / testing::kRadius, sim.max_overlap(), 1e-9) << threads << " threads";
  }
}

// A pipe of L = 0.1 m and D = 4.2 mm filled on a lattice a little closer than a diameter, across the
// periodic seam too, sorted in space and listed as a run keeps them.
SimulationState lattice_state(int threads) {
  SimulationState s;
  constexpr double kLength = 0.1, kPipeRadius = 2.1e-3, kSkin = 0.3e-3;
  const int layers = static_cast<int>(kLength / (1.9 * testing::kRadius));
  const double spacing = kLength / layers;  // < 2 R: neighbours overlap, the seam's layers as well
  std::vector<Eigen::Vector3d> x;
  for (int layer = 0; layer < layers; ++layer)
    for (int a = -1; a <= 1; ++a)
      for (int b = -1; b <= 1; ++b)
        if (std::hypot(a, b) * spacing <= kPipeRadius - testing::kRadius)
          x.emplace_back(a * spacing, b * spacing, (layer + 0.5) * spacing);
  s.neighbors.configure(kPipeRadius, kLength, 2 * testing::kRadius, kSkin);
  for (const int k : s.neighbors.spatial_order(x)) s.x.push_back(x[k]);
  s.image.assign(s.x.size(), 0);
  s.bead_lists.assign(s.x.size(), BeadList{});
  s.wall_contacts.assign(s.x.size(), WallContact{});
  s.neighbors.build(s.x, s.image);
  s.threads = threads;
  return s;
}

TEST(TeamPlan, SharesTheChunksOutInRunsAndFindsEveryBoundaryPair) {
  constexpr int kThreads = 3;
  SimulationState s = lattice_state(kThreads);
  ASSERT_GE(s.chunks(), 2u * kThreads);
  ASSERT_TRUE(s.team.stale(s));
  s.team.plan(s);
  EXPECT_FALSE(s.team.stale(s));

  std::vector<TeamShare> shares;
  for (int k = 0; k < kThreads; ++k) shares.push_back(s.team.share(k));
  EXPECT_EQ(shares.front().first_chunk, 0u);
  EXPECT_EQ(shares.back().end_chunk, s.chunks());
  EXPECT_EQ(shares.back().end_body, static_cast<int>(s.x.size()));
  for (int k = 0; k + 1 < kThreads; ++k) {
    EXPECT_EQ(shares[k].end_chunk, shares[k + 1].first_chunk);
    EXPECT_EQ(shares[k].end_body, s.chunk_begin(shares[k].end_chunk));
    EXPECT_LT(shares[k].first_chunk, shares[k].end_chunk) << "every thread has work";
  }
  const auto owner = [&](int body) {
    int k = 0;
    while (body >= shares[k].end_body) ++k;
    return k;
  };

  // Every listed pair whose second body another thread owns, and no other, once as its first body's
  // outgoing pair and once as its second body's incoming one.
  std::set<int> expected;
  for (int i = 0; i < static_cast<int>(s.x.size()); ++i)
    for (int e = s.neighbors.begin(i); e < s.neighbors.begin(i + 1); ++e)
      if (owner(s.neighbors.entries()[e].j) != owner(i)) expected.insert(e);
  std::set<int> outgoing, incoming, seam;
  for (int k = 0; k < kThreads; ++k) {
    int last_entry = -1;
    std::vector<int> firsts;
    for (const BoundaryPair& p : shares[k].outgoing) {
      EXPECT_EQ(owner(p.first), k);
      EXPECT_GT(p.entry, last_entry) << "by entry";
      last_entry = p.entry;
      EXPECT_EQ(s.neighbors.entries()[p.entry].j, p.second);
      outgoing.insert(p.entry);
      if (firsts.empty() || firsts.back() != p.first) firsts.push_back(p.first);
      if (std::abs(s.x[p.first].z() - s.x[p.second].z()) > 0.5 * 0.1) seam.insert(p.entry);
    }
    ASSERT_EQ(shares[k].deferred.size(), firsts.size()) << "a deferred body for each body with outgoing pairs";
    for (std::size_t d = 0; d < firsts.size(); ++d) EXPECT_EQ(shares[k].deferred[d].body, firsts[d]);
    std::pair<int, int> last{-1, -1};
    for (const int q : shares[k].incoming) {
      const BoundaryPair& p = s.team.pair(q);
      EXPECT_EQ(owner(p.second), k);
      EXPECT_LT(last, std::pair(p.second, p.entry)) << "by second body, then entry";
      last = {p.second, p.entry};
      incoming.insert(p.entry);
    }
  }
  EXPECT_EQ(outgoing, expected);
  EXPECT_EQ(incoming, expected);
  EXPECT_FALSE(seam.empty()) << "pairs across the periodic seam, from the first thread to the last";
  EXPECT_GT(expected.size(), seam.size()) << "and pairs across the splits between threads";

  // The next build, or another number of threads, needs a new plan.
  s.threads = 2;
  EXPECT_TRUE(s.team.stale(s));
}

// The work of bodies first .. end - 1 as the plan counts it (team.h).
double team_work(const SimulationState& s, int first, int end) {
  double sum = 0;
  for (int i = first; i < std::min(end, static_cast<int>(s.x.size())); ++i) sum += TeamPlan::body_work(s, i);
  return sum;
}

// The runs' work is equal to within a chunk's, however it is made: the two shares of the lattice when its
// first half lists more beads, or its last half has its contacts touching.
void expect_even_split(SimulationState& s, bool heavy_first_half) {
  s.team.plan(s);
  const TeamShare first = s.team.share(0), second = s.team.share(1);
  const auto work = [&](const TeamShare& share) {
    return team_work(s, s.chunk_begin(share.first_chunk), s.chunk_begin(share.end_chunk));
  };
  if (heavy_first_half)
    EXPECT_LT(first.end_chunk, s.chunks() / 2) << "fewer, heavier chunks for the first thread";
  else
    EXPECT_GT(first.end_chunk, (s.chunks() + 1) / 2) << "more, lighter chunks for the first thread";
  double heaviest_chunk = 0;
  for (std::size_t chunk = 0; chunk < s.chunks(); ++chunk)
    heaviest_chunk = std::max(heaviest_chunk, team_work(s, s.chunk_begin(chunk), s.chunk_begin(chunk + 1)));
  EXPECT_NEAR(work(first), work(second), heaviest_chunk);
}

TEST(TeamPlan, SplitsTheWorkEvenlyToAChunk) {
  SimulationState listed = lattice_state(2);
  for (std::size_t i = 0; i < listed.x.size() / 2; ++i) listed.bead_lists[i].entries.resize(20);
  expect_even_split(listed, true);

  SimulationState touching = lattice_state(2);
  for (std::size_t i = touching.x.size() / 2; i < touching.x.size(); ++i) {
    touching.wall_contacts[i].touching = true;
    for (int e = touching.neighbors.begin(i); e < touching.neighbors.begin(i + 1); ++e)
      touching.neighbors.entries()[e].touching = true;
  }
  expect_even_split(touching, false);
}

// Thread 0 timed at `slower` times thread 1's seconds per unit of counted work, each long enough to measure.
void time_threads(TeamPlan& plan, const SimulationState& s, double slower) {
  const TeamShare first = plan.share(0), second = plan.share(1);
  const double unit = 1e-8;  // s per unit of work
  for (int evaluation = 0; evaluation < 50; ++evaluation) {
    plan.add_work_time(0, slower * unit * team_work(s, s.chunk_begin(first.first_chunk), s.chunk_begin(first.end_chunk)));
    plan.add_work_time(1, unit * team_work(s, s.chunk_begin(second.first_chunk), s.chunk_begin(second.end_chunk)));
  }
}

// A thread measured slower per unit of work, as on a slower or busier core, gets less work at the next
// plan, and keeps its pace until it is measured again; a new team starts even.
TEST(TeamPlan, GivesAThreadMeasuredSlowerLessWork) {
  SimulationState s = lattice_state(2);
  s.team.plan(s);
  const double total = team_work(s, 0, static_cast<int>(s.x.size()));
  double heaviest_chunk = 0;
  for (std::size_t chunk = 0; chunk < s.chunks(); ++chunk)
    heaviest_chunk = std::max(heaviest_chunk, team_work(s, s.chunk_begin(chunk), s.chunk_begin(chunk + 1)));
  const auto first_work = [&] { return team_work(s, 0, s.team.share(0).end_body); };
  ASSERT_NEAR(first_work(), total / 2, heaviest_chunk);
  ASSERT_LT(4 * heaviest_chunk, total) << "chunks fine enough to see the split move";

  // Each measure moves the paces half way (geometrically), so twelve make them 3:1 to 0.03 %.
  for (int measure = 0; measure < 12; ++measure) {
    time_threads(s.team, s, 3);
    s.team.plan(s);
  }
  EXPECT_NEAR(s.team.pace(0) / s.team.pace(1), 3, 1e-3);
  EXPECT_NEAR(first_work(), total / 4, heaviest_chunk) << "3 w0 = w1";
  s.team.plan(s);  // not timed since: the same paces
  EXPECT_NEAR(first_work(), total / 4, heaviest_chunk);

  // Even a thread timed 100 times slower again and again, descheduled say, keeps some work.
  for (int measure = 0; measure < 10; ++measure) {
    time_threads(s.team, s, 100);
    s.team.plan(s);
  }
  EXPECT_GE(s.team.share(0).end_chunk, 1u);
  EXPECT_EQ(s.team.pace(1), 0.25);

  s.threads = 3;
  s.team.plan(s);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(s.team.pace(k), 1) << "thread " << k;
}

TEST(Threads, FewerThanOneIsRefused) {
  Simulation sim(dense_helix_packing());
  EXPECT_THROW(sim.set_threads(0), ConfigError);
  EXPECT_EQ(sim.threads(), 1);
}

}  // namespace
}  // namespace pipeflow::dem
