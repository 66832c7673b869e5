#pragma once
// How the core's time loop shares a run's bodies out among a team of OpenMP threads (dem/integration.h).
// Internal to the core.
//
// Each thread owns one contiguous run of chunks of bodies (bodies near in space, since they are sorted)
// and evaluates the pairs of its bodies, adding each force to both bodies at once as one thread alone
// does. A pair whose second body another thread owns (a boundary pair: at the split between two threads'
// runs, or across the periodic seam) is evaluated by that second body's thread, before any other force on
// that body, and its force is kept; the first body's thread adds it after the team has met, and the wall
// and bead forces of that body wait with it. So every body sums its forces in the order one thread does
// (its pairs by first body, then its own by second, then the wall and the beads) for any number of
// threads and any split, and the team meets twice a step: after the forces and after the drift.
#include <omp.h>

#include <Eigen/Core>
#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace pipeflow::dem {

struct SimulationState;

// A contact's force on the first body of its pair and the torque on each.
struct PairForce {
  Eigen::Vector3d force, torque;
};

// A listed pair whose two bodies two threads own.
struct BoundaryPair {
  int entry;          // in the neighbour list
  int first, second;  // its bodies
  PairForce force;    // valid while the entry is touching
};

// A body with boundary pairs of its own: its wall and bead forces, kept until those pairs are added.
struct DeferredBody {
  int body;
  Eigen::Vector3d force = Eigen::Vector3d::Zero(), torque = Eigen::Vector3d::Zero();
};

// One thread's part of a force evaluation and a drift.
struct TeamShare {
  std::size_t first_chunk = 0, end_chunk = 0;
  int end_body = 0;                  // the first body of the next thread's run
  std::span<BoundaryPair> outgoing;  // the boundary pairs of its bodies, by entry
  std::span<const int> incoming;     // into TeamPlan::pairs: those it evaluates, by second body and entry
  std::span<DeferredBody> deferred;  // its bodies with outgoing pairs, in order
};

// The team's split of the bodies and its boundary pairs, made again at every neighbour-list build.
class TeamPlan {
 public:
  // Whether plan() must run again before the team advances s.
  bool stale(const SimulationState& s) const;
  // Runs of chunks that take about equal time, and the boundary pairs. A body's work is counted in
  // tests: 2 for its drift and wall test, 1 per listed pair and bead, and kContactWork per contact
  // touching at the last evaluation, for its law (wall, pairs and beads: which touch is known at a plan,
  // the list's rebuild, and changes little before the next). Once every thread has timed its steps'
  // work (add_work_time) for kMinTimed seconds since the last measure, each thread's pace, seconds per
  // unit of counted work, is measured again, and the next plans give each thread counted work in
  // inverse proportion to its pace: a thread on a slower or a busier core, or whose bodies the count
  // misjudges, gets less. Any split gives the same bits.
  static constexpr double kContactWork = 10;
  static constexpr double kMinTimed = 2e-4;  // s
  static double body_work(const SimulationState& s, int body);
  void plan(const SimulationState& s);
  TeamShare share(int thread);
  BoundaryPair& pair(int q) { return pairs_[q]; }
  // One step's work on the thread's share, its force evaluation and its drift, took `seconds`.
  void add_work_time(int thread, double seconds) {
    Timing& t = timing_[static_cast<std::size_t>(thread)];
    t.seconds += seconds;
    t.work += t.share_work;
  }
  // The thread's pace, about 1 for the team's mean (1 until measured).
  double pace(int thread) const { return timing_[static_cast<std::size_t>(thread)].pace; }

 private:
  // Written by its thread alone at every timed step: a cache line each.
  struct alignas(64) Timing {
    double seconds = 0, work = 0;  // timed since the last measure of the pace
    double share_work = 0;         // the counted work of the thread's share in this plan
    double pace = 1;
  };
  // The paces measured again, where every thread with work has been timed long enough.
  void measure_paces();

  std::vector<std::size_t> split_;  // thread k owns chunks split_[k] .. split_[k + 1] - 1
  std::vector<int> end_body_;
  std::vector<BoundaryPair> pairs_;
  std::vector<int> outgoing_begin_, incoming_, incoming_begin_, deferred_begin_;
  std::vector<DeferredBody> deferred_;
  std::vector<Timing> timing_;
  std::int64_t builds_ = -1;
  int threads_ = 0;
  std::size_t bodies_ = 0;
};

// Where a team's threads wait for each other: twice a step, and after the one-thread parts of a list
// rebuild (VelocityVerlet::once). libgomp's barrier took 1.5-1.6 us a meeting on two idle cores, this
// count of arrivals 0.3-0.4 us, and with both cores busy 0.6-1.8 ms against 10-100 us (README Threads): a
// waiting thread spins a little, then sleeps until the last one arrives.
class Meeting {
 public:
  Meeting() = default;
  // Between runs nobody waits: a copy is a fresh meeting.
  Meeting(const Meeting&) {}
  Meeting& operator=(const Meeting&) { return *this; }
  // Returns once all `threads` threads of the team have called it, each seeing what the others wrote before.
  void wait(int threads);

 private:
  static constexpr int kSpins = 4000;  // pauses of about 20 ns before sleeping: some 80 us
  alignas(64) std::atomic<unsigned> arrived_{0};
  alignas(64) std::atomic<unsigned> round_{0};
};

// A thread's time at work in one step, its waits at the meetings left out, for TeamPlan::add_work_time;
// when off it reads no clock.
class WorkClock {
 public:
  explicit WorkClock(bool on) : on_(on) { resume(); }
  void pause() {
    if (on_) seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
  }
  void resume() {
    if (on_) started_ = std::chrono::steady_clock::now();
  }
  void record(TeamPlan& plan, int thread) {
    pause();
    if (on_) plan.add_work_time(thread, seconds_);
  }

 private:
  bool on_;
  double seconds_ = 0;
  std::chrono::steady_clock::time_point started_;
};

// The whole run as one thread's share: no boundary pairs.
TeamShare whole_run(const SimulationState& s);

// The calling thread's number in its team (0 for one thread).
template <bool Team>
int thread_number() {
  if constexpr (Team) return omp_get_thread_num();
  return 0;
}

// The per-thread lines of `lines` this call's threads wrote: all `threads` of a team's, or one thread
// alone's first, whose work was thread 0's (the others may hold a team's of an earlier call).
template <bool Team, class Line>
std::span<const Line> lines_written(const std::vector<Line>& lines, int threads) {
  return std::span(lines).first(Team ? static_cast<std::size_t>(threads) : 1);
}

}  // namespace pipeflow::dem
