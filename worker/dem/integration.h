#pragma once
// Velocity Verlet for a kernel: the kicks, the drift with the periodic wrap and the neighbour-list
// check, and the step loop around the force evaluation. Internal to the core.
#include <Eigen/Core>
#include <cstdint>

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
  static void advance(SimulationState& s, std::int64_t steps) {
    if (steps <= 0) return;
    kick_and_drift(s, s.half_step ? s.dt : 0.5 * s.dt);
    s.half_step = true;
    s.synchronised_valid = false;
    for (std::int64_t step = 0; step < steps; ++step) {
      Forces::accumulate_forces(s, s.dt);
      check_overlap(s);
      if (step + 1 < steps) kick_and_drift(s, s.dt);
    }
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

  // Kicks by tau, moves the bodies one step, clears the forces for the next evaluation and checks
  // the neighbour list, all in one pass.
  static void kick_and_drift(SimulationState& s, double tau) {
    const Kick k(s, tau);
    const double dt = s.dt, length = s.geometry.length;
    const std::size_t n = s.x.size();
    NeighborList::DriftCheck drift_check = s.neighbors.start();
    Eigen::Vector3d sum_v = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < n; ++i) {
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
    if constexpr (M::gravity) s.gravity_displacement += s.gravity.dot(sum_v) * dt;
    ++s.step;
    check_positions(s, drift_check);
    if (s.neighbors.needs_rebuild(drift_check)) s.neighbors.build(s.x, s.image);
  }
};

}  // namespace pipeflow::dem
