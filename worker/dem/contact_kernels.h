#pragma once
// The contact loops of a kernel: pairs from the neighbour list, the wall, and the beads through each
// body's own list. They own traversal, contact history and accumulation; the law of one contact is
// contact_force (dem/contact_laws.h). Internal to the core.
#include <Eigen/Core>

#include <algorithm>
#include <utility>

#include "dem/contact_laws.h"
#include "dem/neighbor_list.h"
#include "dem/overlap.h"
#include "dem/simulation_state.h"
#include "dem/team.h"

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
    s.size_scratch();
    std::fill(s.f.begin(), s.f.end(), Eigen::Vector3d::Zero());
    std::fill(s.t.begin(), s.t.end(), Eigen::Vector3d::Zero());
    accumulate_forces<false>(s, whole_run(s), history_dt);
    record_largest_overlap(s, largest_overlap<false>(s));
  }

  // A thread's share of the contact forces at the current positions, added to s.f and s.t (zero before),
  // and its largest overlap (s.thread_overlaps): first the boundary pairs it evaluates for an earlier
  // thread, then its own pairs, each force added to both bodies, then its bodies' wall and bead contacts.
  // Those of a body with boundary pairs of its own wait in the share for add_boundary_forces()
  // (dem/team.h). Called by every thread of a team (Team) or by one thread alone, on the whole run.
  // Flattened: everything it calls is inlined. Left to itself GCC keeps some of Eigen's small-vector
  // operators out of line in a function this large (12 % of the helix state's time), and the wall and
  // bead sums stay in registers only when their loops are inlined.
  template <bool Team>
  [[gnu::flatten]] static void accumulate_forces(SimulationState& s, const TeamShare& share, double history_dt) {
    const Geometry g = s.geometry;
    const ContactParams pp = s.pp, pw = s.pw, pb = s.pb;
    // In locals: a store to a contact's flag, a bool, may alias anything, and made GCC reload the arrays'
    // addresses for every listed pair.
    NeighborList::Entry* const entries = s.neighbors.entries().data();
    const Eigen::Vector3d* const x = s.x.data();
    LargestOverlap largest;  // a local, which no store to a force may alias
    for (const int q : share.incoming) {
      BoundaryPair& p = s.team.pair(q);
      NeighborList::Entry& e = entries[p.entry];
      if (!pair_contact(s, p.first, x[p.first], x[e.j], e, g, pp, history_dt, largest, p.force)) continue;
      s.f[p.second] -= p.force.force;
      if constexpr (Tangential::enabled) s.t[p.second] += p.force.torque;
    }
    for (std::size_t chunk = share.first_chunk; chunk < share.end_chunk; ++chunk) {
      for (int i = s.chunk_begin(chunk), end = s.chunk_end(chunk); i < end; ++i) {
        const Eigen::Vector3d position = x[i];
        for (int k = s.neighbors.begin(i), k_end = s.neighbors.begin(i + 1); k < k_end; ++k) {
          NeighborList::Entry& e = entries[k];
          if constexpr (Team)
            if (e.j >= share.end_body) break;  // the rest (by j) are boundary pairs, the next thread's
          PairForce c;
          if (!pair_contact(s, i, position, x[e.j], e, g, pp, history_dt, largest, c)) continue;
          s.f[i] += c.force;
          s.f[e.j] -= c.force;
          if constexpr (Tangential::enabled) {
            s.t[i] += c.torque;
            s.t[e.j] += c.torque;
          }
        }
      }
    }
    // Every pair is in but the boundary pairs of the deferred bodies. The wall and the beads are summed
    // apart and then added, so that a deferred body adds them as every other does.
    std::vector<NeighborList::Entry>& scratch = s.bead_scratch[thread_number<Team>()];
    DeferredBody* deferred = share.deferred.data();
    DeferredBody* const deferred_end = deferred + share.deferred.size();
    for (std::size_t chunk = share.first_chunk; chunk < share.end_chunk; ++chunk) {
      for (int i = s.chunk_begin(chunk), end = s.chunk_end(chunk); i < end; ++i) {
        Eigen::Vector3d f = Eigen::Vector3d::Zero(), t = Eigen::Vector3d::Zero();
        const bool touched = fixed_contacts(s, i, g, pw, pb, history_dt, scratch, largest, f, t);
        if (deferred != deferred_end && deferred->body == i) {
          deferred->force = f;
          deferred->torque = t;
          ++deferred;
        } else if (touched) {  // most touch nothing fixed; adding +0 to a sum, never -0, changes no bit
          s.f[i] += f;
          if constexpr (Tangential::enabled) s.t[i] += t;
        }
      }
    }
    s.thread_overlaps[thread_number<Team>()].largest = largest;
  }

  // Once the team has met after accumulate_forces(): the boundary pairs of the share's bodies, in the
  // order of their entries, and then their waiting wall and bead forces.
  static void add_boundary_forces(SimulationState& s, const TeamShare& share) {
    const auto& entries = s.neighbors.entries();
    auto pair = share.outgoing.begin();
    for (const DeferredBody& d : share.deferred) {
      for (; pair != share.outgoing.end() && pair->first == d.body; ++pair) {
        if (!entries[pair->entry].touching) continue;
        s.f[d.body] += pair->force.force;
        if constexpr (Tangential::enabled) s.t[d.body] += pair->force.torque;
      }
      s.f[d.body] += d.force;
      if constexpr (Tangential::enabled) s.t[d.body] += d.torque;
    }
  }

  // The largest overlap of the last evaluation: of a team's threads, or of one thread alone (whose
  // evaluation was thread 0's).
  template <bool Team>
  static LargestOverlap largest_overlap(const SimulationState& s) {
    LargestOverlap largest;
    const std::size_t threads = Team ? static_cast<std::size_t>(s.threads) : 1;
    for (std::size_t k = 0; k < threads; ++k) {
      const LargestOverlap& thread = s.thread_overlaps[k].largest;
      largest.add(thread.body, thread.xi);
    }
    return largest;
  }
  static void record_largest_overlap(SimulationState& s, const LargestOverlap& largest) {
    s.max_xi = largest.xi;
    s.max_xi_body = largest.body;
  }

  // The contact of pair e of body i (at `position`, its partner at `partner`) into `out` (the force on i,
  // the torque on each), or false when they do not touch, and then its history goes. The position and the
  // constants are the caller's copies, so that stores to forces (doubles too) do not make the compiler
  // reload them.
  static bool pair_contact(SimulationState& s, int i, const Eigen::Vector3d& position, const Eigen::Vector3d& partner,
                           NeighborList::Entry& e, const Geometry& g, const ContactParams& pp, double history_dt,
                           LargestOverlap& largest, PairForce& out) {
    double xi;
    Eigen::Vector3d n;
    if (!sphere_overlap(position, partner, 2.0 * g.radius, g.length, xi, n)) {
      if (e.touching) e.touching = false;
      return false;
    }
    largest.add(i, xi);
    const double lever = g.radius - 0.5 * xi;
    Eigen::Vector3d spin = Eigen::Vector3d::Zero();
    if constexpr (Tangential::enabled) spin = lever * (s.w[i] + s.w[e.j]);
    const ContactForce c = contact_force<Damping, Tangential, Normal, Clip>(
        pp, n, xi, s.v[i] - s.v[e.j], spin, current_history(e.touching, e.shear), history_dt);
    out.force = c.total;
    if constexpr (Tangential::enabled) out.torque = -lever * n.cross(c.tangential);
    return true;
  }

  // Body i's contacts with the wall and the beads, added to f and t; whether it touches any.
  // `scratch` is the calling thread's, for a bead list being rebuilt.
  static bool fixed_contacts(SimulationState& s, int i, const Geometry& g, const ContactParams& pw,
                             const ContactParams& pb, double history_dt, std::vector<NeighborList::Entry>& scratch,
                             LargestOverlap& largest, Eigen::Vector3d& f, Eigen::Vector3d& t) {
    double xi;
    Eigen::Vector3d n;
    WallContact& wall = s.wall_contacts[i];
    const bool on_wall = wall_overlap(s.x[i], g, xi, n);
    if (on_wall) {
      largest.add(i, xi);
      apply_fixed_partner(s, i, g, pw, xi, n, current_history(wall.touching, wall.shear), history_dt, f, t);
    } else if (wall.touching) {
      wall.touching = false;
    }
    if constexpr (M::beads) return bead_contacts(s, i, g, pb, history_dt, scratch, largest, f, t) || on_wall;
    return on_wall;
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
  // Adds its force and torque on body i to f and t.
  static void apply_fixed_partner(const SimulationState& s, int i, const Geometry& g, const ContactParams& p,
                                  double xi, const Eigen::Vector3d& n, Eigen::Vector3d& shear, double history_dt,
                                  Eigen::Vector3d& f, Eigen::Vector3d& t) {
    const double lever = g.radius - 0.5 * xi;
    Eigen::Vector3d spin = Eigen::Vector3d::Zero();
    if constexpr (Tangential::enabled) spin = lever * s.w[i];
    const ContactForce c = contact_force<Damping, Tangential, Normal, Clip>(p, n, xi, s.v[i], spin, shear, history_dt);
    f += c.total;
    if constexpr (Tangential::enabled) t -= lever * n.cross(c.tangential);
  }

  // Whether body i touches a bead; their forces added to f and t.
  static bool bead_contacts(SimulationState& s, int i, const Geometry& g, const ContactParams& pb, double history_dt,
                            std::vector<NeighborList::Entry>& scratch, LargestOverlap& largest, Eigen::Vector3d& f,
                            Eigen::Vector3d& t) {
    const Eigen::Vector3d p = s.x[i];
    BeadList& list = s.bead_lists[i];
    if (!near_beads(p, g)) {
      if (list.touching) forget_contacts(list);  // it just left its beads
      return false;
    }
    // Beads are fixed: the list holds every bead within reach until the body has moved a whole skin.
    Eigen::Vector3d moved = p - list.reference;
    moved.z() = wrap_axial(moved.z(), g.length);
    if (!list.valid || moved.squaredNorm() > g.skin * g.skin) rebuild_bead_list(s, i, g, scratch);
    list.touching = false;
    for (NeighborList::Entry& e : list.entries) {
      double xi;
      Eigen::Vector3d n;
      if (!sphere_overlap(p, s.wall.beads[e.j], g.radius + g.bead_radius, g.length, xi, n)) {
        if (e.touching) e.touching = false;
        continue;
      }
      largest.add(i, xi);
      list.touching = true;
      apply_fixed_partner(s, i, g, pb, xi, n, current_history(e.touching, e.shear), history_dt, f, t);
    }
    return list.touching;
  }

  static void forget_contacts(BeadList& list) {
    for (NeighborList::Entry& e : list.entries) e.touching = false;
    list.touching = false;
  }

  // The beads within contact distance plus the skin, keeping the history of those still listed.
  static void rebuild_bead_list(SimulationState& s, int i, const Geometry& g, std::vector<NeighborList::Entry>& scratch) {
    BeadList& list = s.bead_lists[i];
    std::swap(list.entries, scratch);
    list.entries.clear();
    const Eigen::Vector3d p = s.x[i];
    const double cutoff = g.radius + g.bead_radius + g.skin;
    s.beads.for_each_near(p.z(), [&](int id, const Eigen::Vector3d& b) {
      Eigen::Vector3d d = p - b;
      d.z() = wrap_axial(d.z(), g.length);
      if (d.squaredNorm() >= cutoff * cutoff) return;
      NeighborList::Entry entry{id, false, Eigen::Vector3d::Zero()};
      for (const NeighborList::Entry& old : scratch)
        if (old.j == id) entry = old;
      list.entries.push_back(entry);
    });
    list.reference = p;
    list.valid = true;
  }
};

}  // namespace pipeflow::dem
