#pragma once
// Velocity Verlet for a kernel: the kicks, the drift with the periodic wrap and the neighbour-list
// check, and the step loop around the force evaluation. Internal to the core.
#include <Eigen/Core>
#include <algorithm>
#include <cstdint>
#include <exception>

#include "dem/contact_kernels.h"
#include "dem/guards.h"
#include "dem/neighbor_list.h"
#include "dem/simulation_state.h"
#include "dem/team.h"

namespace pipeflow::dem {

// A team's meetings (dem/team.h). One thread alone meets no one and runs no OpenMP construct at all, so
// that a caller's own parallel region (one simulation per thread, say) never binds it.
template <bool Team>
void meet(SimulationState& s) {
  if constexpr (Team) s.meeting.wait(s.threads);
}

template <class M>
struct VelocityVerlet {
  using Forces = ContactKernel<M>;
  static constexpr bool kRotation = M::Tangential::enabled;
  static constexpr std::int64_t kTimedEvery = 4;  // steps

  // Velocity Verlet as leapfrog: the half kicks around a step's force evaluation merge into one
  // full kick, fused with the next drift into one pass over the bodies. A call ends after a force
  // evaluation, with the second half kick left to the next call (or to synchronise()).
  // With s.threads > 1 one team runs the whole call, each thread on its share of the bodies
  // (dem/team.h), meeting twice a step (Meeting).
  static void advance(SimulationState& s, std::int64_t steps) {
    if (steps <= 0) return;
    s.size_scratch();
    if (s.threads > 1 && s.team.stale(s)) s.team.plan(s);
    const double first_kick = s.half_step ? s.dt : 0.5 * s.dt;
    s.half_step = true;
    s.changed();
    std::exception_ptr failure;  // an exception may not leave its thread's part of the team
    bool alone = s.threads == 1;
    if (!alone) {
#pragma omp parallel num_threads(s.threads)
      {
        // OpenMP gives fewer threads inside a caller's parallel region: then the whole run is one thread's.
        if (omp_get_num_threads() == s.threads) {
          run_steps<true>(s, steps, first_kick, failure);
        } else if (omp_get_thread_num() == 0) {
          alone = true;
        }
      }
    }
    if (alone) run_steps<false>(s, steps, first_kick, failure);
    if (failure) std::rethrow_exception(failure);
  }

  // advance()'s steps, run by every thread of a team (Team) or by one thread alone. After each force
  // evaluation and each drift every thread reaches the same verdict from the chunks' sums; an overlap
  // beyond the limit stops the run before the drift that would follow it.
  template <bool Team>
  static void run_steps(SimulationState& s, std::int64_t steps, double first_kick, std::exception_ptr& failure) {
    if (!drift<Team>(s, share_of<Team>(s), first_kick, failure)) return;
    for (std::int64_t step = 0; step < steps; ++step) {
      const TeamShare share = share_of<Team>(s);  // after the drift, whose rebuild plans again
      const bool last = step + 1 == steps;
      // A team times one step in kTimedEvery, for the plan's paces: a clock read costs some 30 ns.
      WorkClock clock(Team && !last && step % kTimedEvery == 0);
      Forces::template accumulate_forces<Team>(s, share, s.dt);
      clock.pause();
      meet<Team>(s);
      clock.resume();
      if constexpr (Team) Forces::add_boundary_forces(s, share);
      if (!overlap_within_limit<Team>(s, failure) || last) return;
      move_bodies(s, share, s.dt, s.thread_drifts[thread_number<Team>()]);
      clock.record(s.team, thread_number<Team>());
      if (!end_drift<Team>(s, failure)) return;
    }
  }

  static void synchronise(SimulationState& s) {
    if (!s.half_step) return;
    kick(s, 0.5 * s.dt);
    s.half_step = false;
  }

  // In the scene's order of the bodies.
  static void synchronised_velocities(const SimulationState& s) {
    s.v_synchronised.resize(s.x.size());
    s.w_synchronised.resize(s.x.size());
    const Kick k(s, s.half_step ? 0.5 * s.dt : 0.0);
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      Eigen::Vector3d v = s.v[i], w = s.w[i];
      if (s.half_step) kick_body(k, s.f[i], s.t[i], v, w);
      s.v_synchronised[s.id[i]] = v;
      s.w_synchronised[s.id[i]] = w;
    }
    s.synchronised_valid = true;
  }

 private:
  // What a kick by tau adds, per unit force, per unit torque, and from gravity.
  struct Kick {
    double per_force, per_torque;
    Eigen::Vector3d gravity;
    Kick(const SimulationState& s, double tau)
        : per_force(tau * s.inv_mass), per_torque(tau * s.inv_inertia), gravity(tau * s.gravity) {}
  };

  [[gnu::always_inline]] static void kick_body(const Kick& k, const Eigen::Vector3d& f, const Eigen::Vector3d& t,
                                               Eigen::Vector3d& v, Eigen::Vector3d& w) {
    v += k.per_force * f;
    if constexpr (M::gravity) v += k.gravity;
    if constexpr (kRotation) w += k.per_torque * t;
  }

  static void kick(SimulationState& s, double tau) {
    const Kick k(s, tau);
    for (std::size_t i = 0; i < s.x.size(); ++i) kick_body(k, s.f[i], s.t[i], s.v[i], s.w[i]);
  }

  template <bool Team>
  static TeamShare share_of(SimulationState& s) {
    if constexpr (Team) return s.team.share(thread_number<Team>());
    return whole_run(s);
  }

  // work() on thread 0 alone, the others going on or, with Wait, meeting it after (at the team's Meeting,
  // as every wait of a team is), its exception kept for after the team's end.
  template <bool Team, bool Wait, class Work>
  static void once(SimulationState& s, std::exception_ptr& failure, Work work) {
    if (thread_number<Team>() == 0) {
      try {
        work();
      } catch (...) {
        failure = std::current_exception();
      }
    }
    if constexpr (Wait) meet<Team>(s);
  }

  // Every thread, after a force evaluation: whether the largest overlap is within the limit. Thread 0
  // records it (nothing reads it before the team ends) and throws for the team.
  template <bool Team>
  static bool overlap_within_limit(SimulationState& s, std::exception_ptr& failure) {
    const LargestOverlap largest = Forces::template largest_overlap<Team>(s);
    const bool within = !(largest.xi > s.overlap_limit);
    once<Team, false>(s, failure, [&] {
      Forces::record_largest_overlap(s, largest);
      check_overlap(s);
    });
    return within;
  }

  // Kicks every body by tau, moves it one step and clears its forces, each thread its share; then
  // every thread reaches the verdict from the threads' verdicts on their chunks. A rebuild or a failure
  // one thread handles while the others wait; else thread 0 sums the chunks' checks and counts the step
  // while the others go on, since what it writes is read only after the team's next meeting. False when
  // the run must stop.
  template <bool Team>
  static bool drift(SimulationState& s, const TeamShare& share, double tau, std::exception_ptr& failure) {
    move_bodies(s, share, tau, s.thread_drifts[thread_number<Team>()]);
    return end_drift<Team>(s, failure);
  }

  // drift()'s work on the share's bodies, and the thread's verdict on them into `mine`.
  static void move_bodies(SimulationState& s, const TeamShare& share, double tau, ThreadDrift& mine) {
    const Kick k(s, tau);
    const NeighborList::DriftCheck start = s.neighbors.start();
    // The chunks' results go out in batches. Thread 0 reads them all after the meeting, so the
    // owner's next store to each misses on a line another core holds, and x86 commits stores in
    // order: one such store per chunk, spread through the loop, made a team's drift half as slow again
    // (README Threads).
    NeighborList::DriftVerdict verdict;
    for (std::size_t first = share.first_chunk; first < share.end_chunk; first += ThreadDrift::kBatch) {
      const std::size_t end = std::min(first + ThreadDrift::kBatch, share.end_chunk);
      for (std::size_t chunk = first; chunk < end; ++chunk) {
        ChunkDrift& result = mine.batch[chunk - first];
        result = kick_and_drift(s, chunk, k, start);
        verdict.add(result.check);
      }
      std::copy(mine.batch.begin(), mine.batch.begin() + static_cast<std::ptrdiff_t>(end - first),
                s.chunk_drift.begin() + static_cast<std::ptrdiff_t>(first));
    }
    mine.verdict = verdict;
  }

  // drift()'s meeting and verdict. Where one chunk's sum of displacements is not finite, the sum of all
  // is not either; where every chunk's is and the sum of all is not, the deviations are huge (a rebuild)
  // and finish_drift() stops the run on that sum, as it would have without the verdict.
  template <bool Team>
  static bool end_drift(SimulationState& s, std::exception_ptr& failure) {
    meet<Team>(s);
    NeighborList::DriftVerdict verdict;
    for (const ThreadDrift& thread : lines_written<Team>(s.thread_drifts, s.threads)) verdict.add(thread.verdict);
    const bool finite = verdict.finite();
    const bool rebuild = finite && s.neighbors.exceeds_skin(verdict);
    if (!finite || rebuild) {
      once<Team, true>(s, failure, [&] { finish_drift(s); });
      if (rebuild && !failure) rebuild_neighbors<Team>(s, failure);
      return finite && !failure;  // after the team's meeting, so every thread reads the same
    }
    once<Team, false>(s, failure, [&] { finish_drift(s); });
    return true;
  }

  // work() on every thread of a team, its exception kept for after the team's end.
  template <class Work>
  static void on_each_thread(std::exception_ptr& failure, Work work) {
    try {
      work();
    } catch (...) {
#pragma omp critical(pipeflow_team_failure)
      failure = std::current_exception();
    }
  }

  // The neighbour list rebuilt, and a team's plan with it. A team sorts the bodies into cells on one
  // thread; renumbers the bodies' arrays on one and the listed pairs on another at once (the team's
  // rebuild of the smooth bench state: 771-793k -> 665-682k cycles); shares out the bodies whose pairs it
  // lists (the same list for any number of threads); and joins the parts of the list on one thread while
  // the others wait. Built by one thread alone, the list kept the other waiting for 3-4 % of the time in
  // the benchmark states on two, and would by the same count for a third of it on 16.
  template <bool Team>
  static void rebuild_neighbors(SimulationState& s, std::exception_ptr& failure) {
    if constexpr (!Team) {
      once<Team, true>(s, failure, [&] { s.build_neighbors(); });
    } else {
      const std::size_t threads = static_cast<std::size_t>(s.threads), bodies = s.x.size();
      once<Team, true>(s, failure, [&] { s.sort_for_build(threads); });
      if (failure) return;
      const int thread = thread_number<Team>();
      if (s.renumbering()) {
        on_each_thread(failure, [&] {
          if (thread == 0) s.renumber_bodies();
          if (thread == 1) s.neighbors.reorder(s.build_order);
        });
        meet<Team>(s);
        if (failure) return;
      }
      const std::size_t part = static_cast<std::size_t>(thread);
      on_each_thread(failure,
                     [&] { s.neighbors.build_part(s.x, part, bodies * part / threads, bodies * (part + 1) / threads); });
      meet<Team>(s);
      if (failure) return;
      once<Team, true>(s, failure, [&] {
        s.neighbors.end_build(s.x, s.image);
        s.list_built();
      });
    }
  }

  // Kicks the chunk's bodies by k, moves them one step, clears their forces for the next evaluation and
  // checks their displacements for the neighbour list.
  static ChunkDrift kick_and_drift(SimulationState& s, std::size_t chunk, const Kick& k,
                                   const NeighborList::DriftCheck& start) {
    const double dt = s.dt, length = s.geometry.length;
    // Through pointers marked __restrict: else every store of an Eigen packet, which may alias
    // anything, made GCC reload the arrays' addresses and keep the sums on the stack.
    Eigen::Vector3d* __restrict x = s.x.data();
    Eigen::Vector3d* __restrict v = s.v.data();
    Eigen::Vector3d* __restrict w = s.w.data();
    Eigen::Vector3d* __restrict f = s.f.data();
    Eigen::Vector3d* __restrict t = s.t.data();
    int* __restrict image = s.image.data();
    NeighborList::DriftCheck drift_check = start;
    Eigen::Vector3d sum_v = Eigen::Vector3d::Zero();
    for (std::size_t i = s.chunk_begin(chunk), end = s.chunk_end(chunk); i < end; ++i) {
      // In locals, each body's values are loaded once and stored once.
      Eigen::Vector3d position = x[i], velocity = v[i], angular_velocity = w[i];
      kick_body(k, f[i], t[i], velocity, angular_velocity);
      position += dt * velocity;
      if constexpr (M::gravity) sum_v += velocity;
      if (position.z() >= length) {
        position.z() -= length;
        ++image[i];
      } else if (position.z() < 0) {
        position.z() += length;
        if (position.z() >= length) position.z() = 0;  // -tiny + L rounds to L
        --image[i];
      }
      x[i] = position;
      v[i] = velocity;
      if constexpr (kRotation) w[i] = angular_velocity;
      f[i].setZero();  // the next force evaluation adds to them
      if constexpr (kRotation) t[i].setZero();
      drift_check.add(s.neighbors.displacement(i, position, image[i]));
    }
    return {drift_check, sum_v};
  }

  // After every chunk has drifted, on one thread: the chunks' checks summed in their order, gravity's
  // work, the step counted, and the neighbour list's drift point moved.
  static void finish_drift(SimulationState& s) {
    NeighborList::DriftCheck drift_check = s.chunk_drift[0].check;
    for (std::size_t chunk = 1; chunk < s.chunks(); ++chunk) drift_check.merge(s.chunk_drift[chunk].check);
    if constexpr (M::gravity) {
      Eigen::Vector3d sum_v = s.chunk_drift[0].velocity;
      for (std::size_t chunk = 1; chunk < s.chunks(); ++chunk) sum_v += s.chunk_drift[chunk].velocity;
      s.gravity_displacement += s.gravity.dot(sum_v) * s.dt;
    }
    ++s.step;
    check_positions(s, drift_check);
    s.neighbors.move_drift_point(drift_check);
  }
};

}  // namespace pipeflow::dem
