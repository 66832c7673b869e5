#pragma once
// Fixed wall beads binned along z, so a body near the wall finds the few beads it can touch without
// a neighbour list (beads never move, so there is nothing to rebuild).
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <vector>

#include "dem/cell_grid.h"
#include "dem/neighbor_list.h"

namespace pipeflow::dem {

class BeadGrid {
 public:
  BeadGrid() = default;
  // reach: the largest axial distance at which a body can touch a bead (R + r_s).
  BeadGrid(const std::vector<Eigen::Vector3d>& beads, double length, double reach) {
    if (beads.empty()) return;
    // At least `reach` wide, and no more bins than the beads need (dem/cell_grid.h): a few beads in a
    // long pipe take memory by their number.
    const double bins = std::min(std::floor(length / reach),
                                 std::max(kMinCells, kCellsPerBody * static_cast<double>(beads.size())));
    bins_ = bins < 3 ? 1 : static_cast<int>(bins);
    bin_width_ = length / bins_;
    std::vector<int> order(beads.size());
    for (std::size_t k = 0; k < beads.size(); ++k) order[k] = static_cast<int>(k);
    std::stable_sort(order.begin(), order.end(),
                     [&](int a, int b) { return bin_of(beads[a].z()) < bin_of(beads[b].z()); });
    bin_start_.assign(bins_ + 1, 0);
    for (int k : order) {
      ids_.push_back(k);
      positions_.push_back(beads[k]);
      ++bin_start_[bin_of(beads[k].z()) + 1];
    }
    for (int b = 0; b < bins_; ++b) bin_start_[b + 1] += bin_start_[b];
  }

  bool empty() const { return ids_.empty(); }
  int bins() const { return bins_; }

  // Calls visit(bead_id, bead_position) for every bead within one bin of z.
  template <class Visit>
  void for_each_near(double z, Visit&& visit) const {
    if (empty()) return;
    const int centre = bin_of(z);
    const int span = bins_ == 1 ? 0 : 1;
    for (int offset = -span; offset <= span; ++offset) {
      const int b = (centre + offset + bins_) % bins_;
      for (int k = bin_start_[b]; k < bin_start_[b + 1]; ++k) visit(ids_[k], positions_[k]);
    }
  }

 private:
  int bin_of(double z) const {
    return std::clamp(static_cast<int>(std::floor(z / bin_width_)), 0, bins_ - 1);
  }

  double bin_width_ = 1;
  int bins_ = 1;
  std::vector<int> bin_start_, ids_;
  std::vector<Eigen::Vector3d> positions_;
};

}  // namespace pipeflow::dem
