#pragma once
// The contact loops of a kernel: pairs from the neighbour list, the wall, and the beads through each
// body's own list. They own traversal, contact history and accumulation; the law is contact_force
// (dem/contact_laws.h). A contact found touching waits in a batch, and the batch's laws are computed two
// at a time (dem/lanes.h), since one contact's law is a chain of square roots and divisions that leaves
// the core mostly waiting; the forces are then added in the order the contacts were found, so that every
// sum has the bits it had with one contact at a time. Internal to the core.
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

// A touching pair whose law waits in a PairBatch, to be computed beside another (dem/lanes.h).
struct TouchingPair {
  int i, j;  // the force is on i, its opposite on j
  Eigen::Vector3d* shear;
  double xi;
  Eigen::Vector3d n;
  int source;  // the caller's
};

// Touching pairs in the order they were found, and their forces once computed.
struct PairBatch {
  static constexpr int kSize = 16;
  TouchingPair pairs[kSize];
  PairForce forces[kSize];
  int count = 0;
  void add(const TouchingPair& p) { pairs[count++] = p; }
  bool full() const { return count == kSize; }
};

// The wall and bead contacts are found, computed and added this many chunks at a time: enough contacts
// that few lanes stay empty (a chunk has ~5 wall contacts in the benchmark states; 1-4 % faster than one
// chunk at a time), few enough bodies (1024) that they are still in cache when their forces are added.
inline constexpr std::size_t kFixedChunks = 16;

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
    PairBatch batch;
    for (const int q : share.incoming) {
      BoundaryPair& p = s.team.pair(q);
      NeighborList::Entry& e = entries[p.entry];
      if (!touching_pair(p.first, x[p.first], x[e.j], e, g, largest, batch, q)) continue;
      if (batch.full()) evaluate_incoming(s, g, pp, history_dt, batch);
    }
    evaluate_incoming(s, g, pp, history_dt, batch);
    for (std::size_t chunk = share.first_chunk; chunk < share.end_chunk; ++chunk) {
      for (int i = s.chunk_begin(chunk), end = s.chunk_end(chunk); i < end; ++i) {
        const Eigen::Vector3d position = x[i];
        for (int k = s.neighbors.begin(i), k_end = s.neighbors.begin(i + 1); k < k_end; ++k) {
          NeighborList::Entry& e = entries[k];
          if constexpr (Team)
            if (e.j >= share.end_body) break;  // the rest (by j) are boundary pairs, the next thread's
          if (!touching_pair(i, position, x[e.j], e, g, largest, batch, 0)) continue;
          if (batch.full()) evaluate_own(s, g, pp, history_dt, batch);
        }
      }
    }
    evaluate_own(s, g, pp, history_dt, batch);
    // Every pair is in but the boundary pairs of the deferred bodies. The wall and the beads are summed
    // apart and then added, so that a deferred body adds them as every other does.
    const std::size_t thread = static_cast<std::size_t>(thread_number<Team>());
    std::vector<NeighborList::Entry>& scratch = s.bead_scratch[thread];
    FixedBatch& wall = s.wall_batches[thread];
    FixedBatch& beads = s.bead_batches[thread];
    for (DeferredBody& d : share.deferred) d.force = d.torque = Eigen::Vector3d::Zero();  // for those touching nothing
    DeferredBody* deferred = share.deferred.data();
    DeferredBody* const deferred_end = deferred + share.deferred.size();
    for (std::size_t chunk = share.first_chunk; chunk < share.end_chunk; chunk += kFixedChunks) {
      // The chunks' contacts found, then their laws computed, then added body by body.
      wall.clear();
      beads.clear();
      const int end = s.chunk_end(std::min(chunk + kFixedChunks, share.end_chunk) - 1);
      for (int i = s.chunk_begin(chunk); i < end; ++i) find_fixed_contacts(s, i, g, scratch, largest, wall, beads);
      evaluate_fixed(s, g, pw, history_dt, wall);
      if constexpr (M::beads) evaluate_fixed(s, g, pb, history_dt, beads);
      const std::size_t walls = wall.contacts.size(), bead_contacts = beads.contacts.size();
      for (std::size_t w = 0, b = 0; w < walls || b < bead_contacts;) {
        const bool wall_first = b == bead_contacts || (w < walls && wall.contacts[w].body <= beads.contacts[b].body);
        const int i = wall_first ? wall.contacts[w].body : beads.contacts[b].body;
        Eigen::Vector3d f = Eigen::Vector3d::Zero(), t = Eigen::Vector3d::Zero();  // its wall contact, then its beads
        for (; w < walls && wall.contacts[w].body == i; ++w) add(wall.forces[w], f, t);
        for (; b < bead_contacts && beads.contacts[b].body == i; ++b) add(beads.forces[b], f, t);
        while (deferred != deferred_end && deferred->body < i) ++deferred;
        if (deferred != deferred_end && deferred->body == i) {
          deferred->force = f;
          deferred->torque = t;
        } else {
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
    for (const ThreadOverlap& thread : lines_written<Team>(s.thread_overlaps, s.threads))
      largest.add(thread.largest.body, thread.largest.xi);
    return largest;
  }
  static void record_largest_overlap(SimulationState& s, const LargestOverlap& largest) {
    s.max_xi = largest.xi;
    s.max_xi_body = largest.body;
  }

  // Whether pair e of body i (at `position`, its partner at `partner`) touches: if so it waits in the
  // batch for its law, with `source` for the caller, else its history goes. The position and the constants
  // are the caller's copies, so that stores to forces (doubles too) do not make the compiler reload them.
  static bool touching_pair(int i, const Eigen::Vector3d& position, const Eigen::Vector3d& partner,
                            NeighborList::Entry& e, const Geometry& g, LargestOverlap& largest, PairBatch& batch,
                            int source) {
    double xi;
    Eigen::Vector3d n;
    if (!sphere_overlap(position, partner, 2.0 * g.radius, g.length, xi, n)) {
      if (e.touching) e.touching = false;
      return false;
    }
    largest.add(i, xi);
    current_history(e.touching, e.shear);
    batch.add({i, e.j, &e.shear, xi, n, source});
    return true;
  }

  // The laws of the batch's pairs, two at a time, into batch.forces: the force on the first body and the
  // torque on each.
  static void evaluate_pairs(const SimulationState& s, const Geometry& g, const ContactParams& pp, double history_dt,
                             PairBatch& batch) {
    for (int k = 0; k < batch.count; k += 2) {
      const TouchingPair& a = batch.pairs[k];
      const TouchingPair& b = batch.pairs[std::min(k + 1, batch.count - 1)];  // a lone pair fills both lanes
      Lanes3 spin_sum{};
      if constexpr (Tangential::enabled) spin_sum = lanes(s.w[a.i], s.w[b.i]) + lanes(s.w[a.j], s.w[b.j]);
      two_contacts(pp, g, history_dt, Lanes{a.xi, b.xi}, lanes(a.n, b.n),
                   lanes(s.v[a.i], s.v[b.i]) - lanes(s.v[a.j], s.v[b.j]), spin_sum, a.shear, b.shear,
                   batch.forces + k, std::min(2, batch.count - k));
    }
  }

  // Two contacts' laws, one in each lane, into out[0 .. used - 1] (the second lane's only when used is 2):
  // the force on the body and the torque on it (on each of a pair). spin_sum is w_i + w_j of a pair, w_i
  // of a contact with a partner at rest.
  [[gnu::always_inline]] static void two_contacts(const ContactParams& p, const Geometry& g, double history_dt,
                                                  Lanes xi, const Lanes3& n, const Lanes3& v_rel,
                                                  const Lanes3& spin_sum, Eigen::Vector3d* shear_a,
                                                  Eigen::Vector3d* shear_b, PairForce* out, int used) {
    const Lanes lever = g.radius - 0.5 * xi;
    Lanes3 spin{}, shear{};
    if constexpr (Tangential::enabled) {
      spin = lever * spin_sum;
      shear = lanes(*shear_a, *shear_b);
    }
    const LaneContact c = contact_force<Damping, Tangential, Normal, Clip>(p, n, xi, v_rel, spin, shear, history_dt);
    const Lanes3 torque = -lever * cross(n, c.tangential);
    Eigen::Vector3d* const history[2] = {shear_a, shear_b};
    for (int l = 0; l < used; ++l) {
      out[l].force = lane(c.total, l);
      if constexpr (Tangential::enabled) {
        *history[l] = lane(shear, l);
        out[l].torque = lane(torque, l);
      }
    }
  }

  // The batch's pairs of the thread's own bodies, each force added to both, in the order they were found.
  static void evaluate_own(SimulationState& s, const Geometry& g, const ContactParams& pp, double history_dt,
                           PairBatch& batch) {
    evaluate_pairs(s, g, pp, history_dt, batch);
    for (int k = 0; k < batch.count; ++k) {
      const TouchingPair& p = batch.pairs[k];
      const PairForce& c = batch.forces[k];
      s.f[p.i] += c.force;
      s.f[p.j] -= c.force;
      if constexpr (Tangential::enabled) {
        s.t[p.i] += c.torque;
        s.t[p.j] += c.torque;
      }
    }
    batch.count = 0;
  }

  // The batch's boundary pairs an earlier thread's first body waits for (source: the pair's number in the
  // plan): the force kept for that thread, and added to the thread's own second body.
  static void evaluate_incoming(SimulationState& s, const Geometry& g, const ContactParams& pp, double history_dt,
                                PairBatch& batch) {
    evaluate_pairs(s, g, pp, history_dt, batch);
    for (int k = 0; k < batch.count; ++k) {
      BoundaryPair& p = s.team.pair(batch.pairs[k].source);
      p.force = batch.forces[k];
      s.f[p.second] -= p.force.force;
      if constexpr (Tangential::enabled) s.t[p.second] += p.force.torque;
    }
    batch.count = 0;
  }

  // Body i's contacts with the wall and the beads, into the two batches. `scratch` is the calling thread's,
  // for a bead list being rebuilt.
  static void find_fixed_contacts(SimulationState& s, int i, const Geometry& g,
                                  std::vector<NeighborList::Entry>& scratch, LargestOverlap& largest,
                                  FixedBatch& wall, FixedBatch& beads) {
    double xi;
    Eigen::Vector3d n;
    WallContact& contact = s.wall_contacts[i];
    if (wall_overlap(s.x[i], g, xi, n)) {
      largest.add(i, xi);
      wall.contacts.push_back({i, &current_history(contact.touching, contact.shear), xi, n});
    } else if (contact.touching) {
      contact.touching = false;
    }
    if constexpr (M::beads) find_bead_contacts(s, i, g, scratch, largest, beads);
  }

  // The laws of the batch's contacts with a partner of infinite mass at rest (the wall or a bead), two at a
  // time, into batch.forces.
  static void evaluate_fixed(const SimulationState& s, const Geometry& g, const ContactParams& p, double history_dt,
                             FixedBatch& batch) {
    const int count = static_cast<int>(batch.contacts.size());
    batch.forces.resize(batch.contacts.size());
    for (int k = 0; k < count; k += 2) {
      const FixedContact& a = batch.contacts[k];
      const FixedContact& b = batch.contacts[std::min(k + 1, count - 1)];  // a lone contact fills both lanes
      Lanes3 spin_sum{};
      if constexpr (Tangential::enabled) spin_sum = lanes(s.w[a.body], s.w[b.body]);
      two_contacts(p, g, history_dt, Lanes{a.xi, b.xi}, lanes(a.n, b.n), lanes(s.v[a.body], s.v[b.body]), spin_sum,
                   a.shear, b.shear, batch.forces.data() + k, std::min(2, count - k));
    }
  }

  // Adds a fixed contact's force to a body's sums f and t.
  static void add(const PairForce& c, Eigen::Vector3d& f, Eigen::Vector3d& t) {
    f += c.force;
    if constexpr (Tangential::enabled) t += c.torque;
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

  // Body i's contacts with the beads, into the batch.
  static void find_bead_contacts(SimulationState& s, int i, const Geometry& g,
                                 std::vector<NeighborList::Entry>& scratch, LargestOverlap& largest,
                                 FixedBatch& beads) {
    const Eigen::Vector3d p = s.x[i];
    BeadList& list = s.bead_lists[i];
    if (!near_beads(p, g)) {
      if (list.touching) forget_contacts(list);  // it just left its beads
      return;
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
      beads.contacts.push_back({i, &current_history(e.touching, e.shear), xi, n});
    }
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
