#pragma once
// The contact loops of a kernel: pairs from the neighbour list, the wall, and the beads through each
// body's own list. They own traversal, contact history and accumulation; the law of one contact is
// contact_force (dem/contact_laws.h). Internal to the core.
#include <Eigen/Core>
#include <utility>

#include "dem/contact_laws.h"
#include "dem/neighbor_list.h"
#include "dem/overlap.h"
#include "dem/simulation_state.h"

namespace pipeflow::dem {

// The tangential history of a contact that may have just begun: it starts from zero.
inline Eigen::Vector3d& current_history(bool& touching, Eigen::Vector3d& shear) {
  if (!touching) {
    shear.setZero();
    touching = true;
  }
  return shear;
}

template <class M>
struct ContactKernel {
  using Normal = typename M::Normal;
  using Damping = typename M::Damping;
  using Clip = typename M::Clip;
  using Tangential = typename M::Tangential;

  static void compute_forces(SimulationState& s, double history_dt) {
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      s.f[i].setZero();
      s.t[i].setZero();
    }
    accumulate_forces(s, history_dt);
  }

  // Adds the contact forces at the current positions to s.f and s.t, and records the largest overlap.
  static void accumulate_forces(SimulationState& s, double history_dt) {
    const Geometry g = s.geometry;
    const ContactParams pp = s.pp, pw = s.pw, pb = s.pb;
    const int n_bodies = static_cast<int>(s.x.size());
    double max_xi = 0;
    long max_xi_body = -1;
    auto track_overlap = [&](int i, double xi) {
      if (xi > max_xi) {
        max_xi = xi;
        max_xi_body = i;
      }
    };

    auto& entries = s.neighbors.entries();
    for (int i = 0; i < n_bodies; ++i) {
      const Eigen::Vector3d xi_position = s.x[i];
      for (int k = s.neighbors.begin(i), end = s.neighbors.begin(i + 1); k < end; ++k) {
        NeighborList::Entry& e = entries[k];
        double xi;
        Eigen::Vector3d n;
        if (!sphere_overlap(xi_position, s.x[e.j], 2.0 * g.radius, g.length, xi, n)) {
          if (e.touching) e.touching = false;  // contact lost: its history goes
          continue;
        }
        track_overlap(i, xi);
        const double lever = g.radius - 0.5 * xi;
        Eigen::Vector3d spin = Eigen::Vector3d::Zero();
        if constexpr (Tangential::enabled) spin = lever * (s.w[i] + s.w[e.j]);
        const ContactForce c = contact_force<Damping, Tangential, Normal, Clip>(
            pp, n, xi, s.v[i] - s.v[e.j], spin, current_history(e.touching, e.shear), history_dt);
        s.f[i] += c.total;
        s.f[e.j] -= c.total;
        if constexpr (Tangential::enabled) {
          const Eigen::Vector3d torque = -lever * n.cross(c.tangential);
          s.t[i] += torque;
          s.t[e.j] += torque;
        }
      }
    }

    for (int i = 0; i < n_bodies; ++i) {
      double xi;
      Eigen::Vector3d n;
      WallContact& wall = s.wall_contacts[i];
      if (wall_overlap(s.x[i], g, xi, n)) {
        track_overlap(i, xi);
        apply_fixed_partner(s, i, g, pw, xi, n, current_history(wall.touching, wall.shear), history_dt);
      } else if (wall.touching) {
        wall.touching = false;
      }
      if constexpr (M::beads) bead_contacts(s, i, g, pb, history_dt, track_overlap);
    }
    s.max_xi = max_xi;
    s.max_xi_body = max_xi_body;
  }

  // The elastic energy of every contact at the current positions, J.
  static double elastic_energy(const SimulationState& s) {
    double sum = 0;
    double xi;
    Eigen::Vector3d n;
    const Geometry& g = s.geometry;
    for (int i = 0; i < static_cast<int>(s.x.size()); ++i) {
      for (int k = s.neighbors.begin(i); k < s.neighbors.begin(i + 1); ++k)
        if (sphere_overlap(s.x[i], s.x[s.neighbors.entries()[k].j], 2.0 * g.radius, g.length, xi, n))
          sum += Normal::energy(s.pp, xi);
      if (wall_overlap(s.x[i], g, xi, n)) sum += Normal::energy(s.pw, xi);
      if (near_beads(s.x[i], g))
        s.beads.for_each_near(s.x[i].z(), [&](int, const Eigen::Vector3d& b) {
          if (sphere_overlap(s.x[i], b, g.radius + g.bead_radius, g.length, xi, n)) sum += Normal::energy(s.pb, xi);
        });
    }
    return sum;
  }

  // A contact with a partner of infinite mass at rest (the wall or a bead).
  [[gnu::always_inline]] static void apply_fixed_partner(SimulationState& s, int i, const Geometry& g,
                                                         const ContactParams& p, double xi, const Eigen::Vector3d& n,
                                                         Eigen::Vector3d& shear, double history_dt) {
    const double lever = g.radius - 0.5 * xi;
    Eigen::Vector3d spin = Eigen::Vector3d::Zero();
    if constexpr (Tangential::enabled) spin = lever * s.w[i];
    const ContactForce c = contact_force<Damping, Tangential, Normal, Clip>(p, n, xi, s.v[i], spin, shear, history_dt);
    s.f[i] += c.total;
    if constexpr (Tangential::enabled) s.t[i] -= lever * n.cross(c.tangential);
  }

  template <class Track>
  static void bead_contacts(SimulationState& s, int i, const Geometry& g, const ContactParams& pb,
                            double history_dt, Track& track_overlap) {
    const Eigen::Vector3d p = s.x[i];
    BeadList& list = s.bead_lists[i];
    if (!near_beads(p, g)) {
      if (list.touching) forget_contacts(list);  // it just left its beads
      return;
    }
    // Beads are fixed: the list holds every bead within reach until the body has moved a whole skin.
    Eigen::Vector3d moved = p - list.reference;
    moved.z() = wrap_axial(moved.z(), g.length);
    if (!list.valid || moved.squaredNorm() > g.skin * g.skin) rebuild_bead_list(s, i, g);
    list.touching = false;
    for (NeighborList::Entry& e : list.entries) {
      double xi;
      Eigen::Vector3d n;
      if (!sphere_overlap(p, s.wall.beads[e.j], g.radius + g.bead_radius, g.length, xi, n)) {
        if (e.touching) e.touching = false;
        continue;
      }
      track_overlap(i, xi);
      list.touching = true;
      apply_fixed_partner(s, i, g, pb, xi, n, current_history(e.touching, e.shear), history_dt);
    }
  }

  static void forget_contacts(BeadList& list) {
    for (NeighborList::Entry& e : list.entries) e.touching = false;
    list.touching = false;
  }

  // The beads within contact distance plus the skin, keeping the history of those still listed.
  static void rebuild_bead_list(SimulationState& s, int i, const Geometry& g) {
    BeadList& list = s.bead_lists[i];
    std::swap(list.entries, s.bead_scratch);
    list.entries.clear();
    const Eigen::Vector3d p = s.x[i];
    const double cutoff = g.radius + g.bead_radius + g.skin;
    s.beads.for_each_near(p.z(), [&](int id, const Eigen::Vector3d& b) {
      Eigen::Vector3d d = p - b;
      d.z() = wrap_axial(d.z(), g.length);
      if (d.squaredNorm() >= cutoff * cutoff) return;
      NeighborList::Entry entry{id, false, Eigen::Vector3d::Zero()};
      for (const NeighborList::Entry& old : s.bead_scratch)
        if (old.j == id) entry = old;
      list.entries.push_back(entry);
    });
    list.reference = p;
    list.valid = true;
  }
};

}  // namespace pipeflow::dem
