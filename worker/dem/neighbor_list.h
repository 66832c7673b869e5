#pragma once
// Verlet neighbour list with a skin, built through a cell grid, periodic in z. Each pair is listed
// once (j > i) and carries its tangential history, which survives rebuilds while the pair stays listed.
#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

namespace pipeflow::dem {

class NeighborList {
 public:
  struct Entry {
    int j;
    bool touching;          // in contact at the last force evaluation; false: shear is stale
    Eigen::Vector3d shear;  // accumulated tangential displacement of the contact, m
  };

  // Particles live within radius `extent` of the axis, z in [0, length). Pairs closer than the
  // contact distance plus the skin are listed.
  void configure(double extent, double length, double contact_distance, double skin);

  struct Check {
    bool rebuild = false;
    long non_finite_body = -1;  // a body whose position is NaN or Inf, or -1
  };
  // Whether the list may have missed a pair: some body moved more than skin/2 away from the drift
  // point since the last build, so that a pair's separation may have changed by more than the skin.
  // Measured from the packing's mean drift, a packing falling as a whole needs no rebuild.
  // images counts each body's crossings of the periodic seam, so that any distance travelled counts.
  Check check(const std::vector<Eigen::Vector3d>& x, const std::vector<int>& images);
  void build(const std::vector<Eigen::Vector3d>& x, const std::vector<int>& images);
  // build() in parts, for a team: begin_build on one thread; build_part of each part, which lists bodies
  // first .. end - 1, on any thread, each part's bodies after the part before; end_build on one thread.
  // begin_build sorts the bodies into the grid's cells and returns their spatial_order(), or nothing
  // where the bodies are in it already; a caller that renumbers its bodies by it calls reorder() before
  // the parts, which then read the renumbered x.
  std::vector<int> begin_build(const std::vector<Eigen::Vector3d>& x, std::size_t parts);
  void build_part(const std::vector<Eigen::Vector3d>& x, std::size_t part, std::size_t first, std::size_t end);
  void end_build(const std::vector<Eigen::Vector3d>& x, const std::vector<int>& images);

  // The bodies in the order of the cells of the grid the next build() uses (z, then y, then x; in a
  // cell by index): order[k] is the body that becomes body k. Bodies near in space then lie near in
  // memory, so that a pair's two bodies share cache lines and a thread's chunk touches few others.
  std::vector<int> spatial_order(const std::vector<Eigen::Vector3d>& x);
  // Renumbers the listed pairs after the bodies were reordered by `order`, the spatial_order() of the
  // grid last sorted, so that the next build keeps the histories of the touching ones; and the grid,
  // so that parts begun by begin_build() need not sort it again.
  void reorder(const std::vector<int>& order);

  // check() body by body, for a caller that visits every body anyway (the time loop folds it into
  // its drift pass): start(), add(displacement(i, x, image)) for every body, then needs_rebuild().
  class DriftCheck {
   public:
    void add(const Eigen::Vector3d& displacement) {
      max_deviation_sq_ = std::max(max_deviation_sq_, (displacement - centre_).squaredNorm());
      sum_ += displacement;
      ++count_;
    }
    // Takes in the bodies `other` checked: the larger deviation, the sums added.
    void merge(const DriftCheck& other) {
      max_deviation_sq_ = std::max(max_deviation_sq_, other.max_deviation_sq_);
      sum_ += other.sum_;
      count_ += other.count_;
    }
    // NaN and Inf propagate into the sum, not through std::max.
    bool finite() const { return sum_.allFinite(); }
    // A check of no body yet, for storage.
    DriftCheck() = default;

   private:
    friend class NeighborList;
    friend class DriftVerdict;
    explicit DriftCheck(const Eigen::Vector3d& centre) : centre_(centre) {}
    Eigen::Vector3d centre_ = Eigen::Vector3d::Zero(), sum_ = Eigen::Vector3d::Zero();
    double max_deviation_sq_ = 0;
    std::size_t count_ = 0;
  };
  // The verdict of many checks without their sums: the largest deviation, and whether every sum is
  // finite. Exact in any order, so that a team's threads take in their own chunks' checks and then one
  // another's (dem/integration.h), and any split of the bodies gives the same verdict.
  class DriftVerdict {
   public:
    void add(const DriftCheck& check) {
      max_deviation_sq_ = std::max(max_deviation_sq_, check.max_deviation_sq_);
      finite_ = finite_ && check.finite();
    }
    void add(const DriftVerdict& other) {
      max_deviation_sq_ = std::max(max_deviation_sq_, other.max_deviation_sq_);
      finite_ = finite_ && other.finite_;
    }
    bool finite() const { return finite_; }

   private:
    friend class NeighborList;
    double max_deviation_sq_ = 0;
    bool finite_ = true;
  };
  // Deviations are measured from the drift point: any point gives a valid bound; this one
  // extrapolates the mean displacement of the last two checks, so a steady drift costs no skin.
  DriftCheck start() const { return DriftCheck(drift_ + drift_step_); }
  // Displacement of body i since the last build.
  Eigen::Vector3d displacement(std::size_t i, const Eigen::Vector3d& x, int image) const {
    Eigen::Vector3d d = x - reference_[i];
    d.z() += image * length_;
    return d;
  }
  // The verdict; the mean displacement becomes the next drift point.
  bool needs_rebuild(const DriftCheck& check);
  // The two halves of needs_rebuild(): the verdict, which every thread of a team can reach on its own,
  // and the move of the drift point, which one thread makes.
  bool exceeds_skin(const DriftCheck& check) const { return check.max_deviation_sq_ > skin_half_sq_; }
  bool exceeds_skin(const DriftVerdict& verdict) const { return verdict.max_deviation_sq_ > skin_half_sq_; }
  void move_drift_point(const DriftCheck& check);

  std::size_t size() const { return offsets_.empty() ? 0 : offsets_.size() - 1; }
  // Entries of body i are entries()[begin(i) .. begin(i + 1)).
  int begin(std::size_t i) const { return offsets_[i]; }
  std::vector<Entry>& entries() { return entries_; }
  const std::vector<Entry>& entries() const { return entries_; }
  std::int64_t builds() const { return builds_; }
  // Cells of the grid of the last build: bounded by the bodies (dem/cell_grid.h), not the pipe's volume.
  std::size_t cells() const { return static_cast<std::size_t>(nxy_) * nxy_ * nz_; }

  // What a build and the drift checks leave behind, for an exact restart (dem/saved_state.h). The
  // cells are scratch of the next build.
  struct State {
    std::vector<int> offsets;
    std::vector<Entry> entries;
    std::vector<Eigen::Vector3d> reference;
    Eigen::Vector3d drift = Eigen::Vector3d::Zero(), drift_step = Eigen::Vector3d::Zero();
    std::int64_t builds = 0;
  };
  State state() const { return {offsets_, entries_, reference_, drift_, drift_step_, builds_}; }
  // After configure(), which it does not replace.
  void restore(State state);

 private:
  // Cells at least the cutoff wide, as many as `bodies` bodies need.
  void size_cells(std::size_t bodies);
  std::array<int, 3> cell_coordinates(const Eigen::Vector3d& p) const;
  // reorder()'s renumbering of the list's pairs.
  void renumber_pairs(const std::vector<int>& order);
  // Sizes the cells for x and sorts the bodies by cell, into the scratch below.
  void sort_by_cell(const std::vector<Eigen::Vector3d>& x);
  std::size_t cell_index(int x, int y, int z) const {
    return (static_cast<std::size_t>(z) * nxy_ + y) * nxy_ + x;
  }

  double extent_ = 0, length_ = 0, cutoff_ = 0, skin_half_sq_ = 0;
  int nxy_ = 1, nz_ = 1;
  double cell_xy_ = 0, cell_z_ = 0;
  std::vector<int> z_offsets_;  // distinct neighbouring z layers (fewer than 3 when the pipe is short)
  std::vector<int> offsets_;
  std::vector<Entry> entries_;
  std::vector<Eigen::Vector3d> reference_;  // unwrapped positions at the last build
  Eigen::Vector3d drift_ = Eigen::Vector3d::Zero();       // mean displacement at the last check
  Eigen::Vector3d drift_step_ = Eigen::Vector3d::Zero();  // its change over the last check
  // Scratch of sort_by_cell: the bodies of cell c are cell_bodies_[cell_start_[c] .. cell_start_[c + 1]).
  std::vector<int> cell_start_, cell_bodies_, body_cell_;
  bool in_cell_order_ = false;  // cell_bodies_ is 0, 1, 2, ...: the bodies are in the grid's order
  // A build's parts: the entries of bodies first .. first + offsets.size() - 2, offsets from the part's start.
  struct Part {
    std::size_t first = 0;
    std::vector<int> offsets;
    std::vector<Entry> entries;
  };
  std::vector<Part> parts_;
  std::int64_t builds_ = 0;
};

// The first body whose position is NaN or infinite, or -1.
inline long first_non_finite(const std::vector<Eigen::Vector3d>& x) {
  for (std::size_t i = 0; i < x.size(); ++i)
    if (!x[i].allFinite()) return static_cast<long>(i);
  return -1;
}

// Minimum-image axial separation for a pipe of length L (|dz| <= L / 2).
inline double wrap_axial(double dz, double length) {
  if (dz > 0.5 * length) return dz - length;
  if (dz < -0.5 * length) return dz + length;
  return dz;
}

}  // namespace pipeflow::dem
