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

namespace pipeflow::dem {

template <class M>
struct VelocityVerlet {
  using Forces = ContactKernel<M>;
  static constexpr bool kRotation = M::Tangential::enabled;

  // Velocity Verlet as leapfrog: the half kicks around a step's force evaluation merge into one
  // full kick, fused with the next drift into one pass over the bodies. A call ends after a force
  // evaluation, with the second half kick left to the next call (or to synchronise()).
  // One team of s.threads threads runs the whole call: the loops below share their bodies out, and
  // what is done once per step (the checks, a neighbour rebuild) one thread does while the rest wait.
  static void advance(SimulationState& s, std::int64_t steps) {
    if (steps <= 0) return;
    s.size_scratch();
    const double first_kick = s.half_step ? s.dt : 0.5 * s.dt;
    s.half_step = true;
    s.synchronised_valid = false;
    std::exception_ptr failure;  // an exception may not leave its thread's part of the team
#pragma omp parallel num_threads(s.threads)
    {
      kick_and_drift(s, first_kick, failure);
      for (std::int64_t step = 0; step < steps && !failure; ++step) {
        Forces::accumulate_forces(s, s.dt);
#pragma omp single
        once(failure, [&] { check_overlap(s); });
        if (!failure && step + 1 < steps) kick_and_drift(s, s.dt, failure);
      }
    }
    if (failure) std::rethrow_exception(failure);
  }

  static void synchronise(SimulationState& s) {
    if (!s.half_step) return;
    kick(s, 0.5 * s.dt);
    s.half_step = false;
  }

  static void synchronised_velocities(const SimulationState& s) {
    s.v_synchronised = s.v;
    s.w_synchronised = s.w;
    if (s.half_step) {
      const Kick k(s, 0.5 * s.dt);
      for (std::size_t i = 0; i < s.x.size(); ++i) kick_body(s, i, k, s.v_synchronised[i], s.w_synchronised[i]);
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

  [[gnu::always_inline]] static void kick_body(const SimulationState& s, std::size_t i, const Kick& k,
                                               Eigen::Vector3d& v, Eigen::Vector3d& w) {
    v += k.per_force * s.f[i];
    if constexpr (M::gravity) v += k.gravity;
    if constexpr (kRotation) w += k.per_torque * s.t[i];
  }
  [[gnu::always_inline]] static void kick_body(SimulationState& s, std::size_t i, const Kick& k) {
    kick_body(s, i, k, s.v[i], s.w[i]);
  }

  static void kick(SimulationState& s, double tau) {
    const Kick k(s, tau);
    for (std::size_t i = 0; i < s.x.size(); ++i) kick_body(s, i, k);
  }

  // What one thread does for the team, with its exception kept for after the team's end.
  template <class Work>
  static void once(std::exception_ptr& failure, Work work) {
    try {
      work();
    } catch (...) {
      failure = std::current_exception();
    }
  }

  // Kicks by tau, moves the bodies one step, clears the forces for the next evaluation and checks the
  // neighbour list, in one pass over the bodies; then one thread sums the chunks' checks and rebuilds
  // the list if it must.
  static void kick_and_drift(SimulationState& s, double tau, std::exception_ptr& failure) {
    const Kick k(s, tau);
    const double dt = s.dt, length = s.geometry.length;
    const std::size_t n = s.x.size();
    const NeighborList::DriftCheck start = s.neighbors.start();
#pragma omp for schedule(static)
    for (std::size_t chunk = 0; chunk < s.chunks(); ++chunk) {
      NeighborList::DriftCheck drift_check = start;
      Eigen::Vector3d sum_v = Eigen::Vector3d::Zero();
      for (std::size_t i = chunk * kChunkBodies, end = std::min(n, i + kChunkBodies); i < end; ++i) {
        kick_body(s, i, k);
        Eigen::Vector3d& x = s.x[i];
        x += dt * s.v[i];
        if constexpr (M::gravity) sum_v += s.v[i];
        if (x.z() >= length) {
          x.z() -= length;
          ++s.image[i];
        } else if (x.z() < 0) {
          x.z() += length;
          if (x.z() >= length) x.z() = 0;  // -tiny + L rounds to L
          --s.image[i];
        }
        s.f[i].setZero();
        if constexpr (kRotation) s.t[i].setZero();
        drift_check.add(s.neighbors.displacement(i, x, s.image[i]));
      }
      s.chunk_drift[chunk] = drift_check;
      if constexpr (M::gravity) s.chunk_velocity[chunk] = sum_v;
    }
#pragma omp single
    once(failure, [&] {
      NeighborList::DriftCheck drift_check = s.chunk_drift[0];
      for (std::size_t chunk = 1; chunk < s.chunks(); ++chunk) drift_check.merge(s.chunk_drift[chunk]);
      if constexpr (M::gravity) {
        Eigen::Vector3d sum_v = s.chunk_velocity[0];
        for (std::size_t chunk = 1; chunk < s.chunks(); ++chunk) sum_v += s.chunk_velocity[chunk];
        s.gravity_displacement += s.gravity.dot(sum_v) * dt;
      }
      ++s.step;
      check_positions(s, drift_check);
      if (s.neighbors.needs_rebuild(drift_check)) s.build_neighbors();
    });
  }
};

}  // namespace pipeflow::dem
