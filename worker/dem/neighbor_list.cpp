#include "dem/neighbor_list.h"

#include <algorithm>
#include <cmath>

namespace pipeflow::dem {

void NeighborList::configure(double extent, double length, double contact_distance, double skin) {
  extent_ = extent;
  length_ = length;
  const double cutoff = contact_distance + skin;
  cutoff_ = cutoff;
  skin_half_sq_ = 0.25 * skin * skin;
  nxy_ = std::max(1, static_cast<int>(std::floor(2.0 * extent / cutoff)));
  cell_xy_ = 2.0 * extent / nxy_;
  nz_ = static_cast<int>(std::floor(length / cutoff));
  if (nz_ < 3) nz_ = 1;  // fewer than three layers: one layer holding everything is exact and simplest
  cell_z_ = length / nz_;
  z_offsets_ = nz_ == 1 ? std::vector<int>{0} : std::vector<int>{-1, 0, 1};
  reference_.clear();  // forces a build
}

void NeighborList::restore(State state) {
  offsets_ = std::move(state.offsets);
  entries_ = std::move(state.entries);
  reference_ = std::move(state.reference);
  drift_ = state.drift;
  drift_step_ = state.drift_step;
  builds_ = state.builds;
}

std::array<int, 3> NeighborList::cell_coordinates(const Eigen::Vector3d& p) const {
  // A body pressed past the wall still belongs to the outermost cell.
  auto xy_index = [&](double c) {
    return std::clamp(static_cast<int>(std::floor((c + extent_) / cell_xy_)), 0, nxy_ - 1);
  };
  return {xy_index(p.x()), xy_index(p.y()),
          std::clamp(static_cast<int>(std::floor(p.z() / cell_z_)), 0, nz_ - 1)};
}

NeighborList::Check NeighborList::check(const std::vector<Eigen::Vector3d>& x, const std::vector<int>& images) {
  Check result;
  result.non_finite_body = first_non_finite(x);
  if (result.non_finite_body >= 0) return result;
  if (reference_.size() != x.size()) {
    result.rebuild = true;
    return result;
  }
  DriftCheck drift_check = start();
  for (std::size_t i = 0; i < x.size(); ++i) drift_check.add(displacement(i, x[i], images[i]));
  result.rebuild = needs_rebuild(drift_check);
  return result;
}

bool NeighborList::needs_rebuild(const DriftCheck& check) {
  if (check.count_ > 0) {
    const Eigen::Vector3d mean = check.sum_ / static_cast<double>(check.count_);
    drift_step_ = mean - drift_;
    drift_ = mean;
  }
  return check.max_deviation_sq_ > skin_half_sq_;
}

void NeighborList::build(const std::vector<Eigen::Vector3d>& x, const std::vector<int>& images) {
  const std::size_t n = x.size();
  const int cells = nxy_ * nxy_ * nz_;
  cell_head_.assign(cells, -1);
  cell_next_.resize(n);
  for (std::size_t i = n; i-- > 0;) {
    const auto [cx, cy, cz] = cell_coordinates(x[i]);
    const int c = (cz * nxy_ + cy) * nxy_ + cx;
    cell_next_[i] = cell_head_[c];
    cell_head_[c] = static_cast<int>(i);
  }

  std::vector<int> new_offsets(n + 1, 0);
  std::vector<Entry> new_entries;
  new_entries.reserve(entries_.size() + n);
  const double cutoff_sq = cutoff_ * cutoff_;
  const bool keep_history = offsets_.size() == n + 1;
  for (std::size_t i = 0; i < n; ++i) {
    new_offsets[i] = static_cast<int>(new_entries.size());
    const int first = static_cast<int>(new_entries.size());
    const auto [cx, cy, cz] = cell_coordinates(x[i]);
    for (int dz : z_offsets_) {
      const int iz = (cz + dz + nz_) % nz_;
      for (int iy = std::max(0, cy - 1); iy <= std::min(nxy_ - 1, cy + 1); ++iy)
        for (int ix = std::max(0, cx - 1); ix <= std::min(nxy_ - 1, cx + 1); ++ix)
          for (int j = cell_head_[(iz * nxy_ + iy) * nxy_ + ix]; j >= 0; j = cell_next_[j]) {
            if (j <= static_cast<int>(i)) continue;
            Eigen::Vector3d d = x[i] - x[j];
            d.z() = wrap_axial(d.z(), length_);
            if (d.squaredNorm() < cutoff_sq) new_entries.push_back({j, false, Eigen::Vector3d::Zero()});
          }
    }
    std::sort(new_entries.begin() + first, new_entries.end(),
              [](const Entry& a, const Entry& b) { return a.j < b.j; });
    if (keep_history) {
      // Both lists of i are sorted by j: carry the contact state of pairs that stay listed.
      auto old_it = entries_.begin() + offsets_[i];
      const auto old_end = entries_.begin() + offsets_[i + 1];
      for (auto it = new_entries.begin() + first; it != new_entries.end() && old_it != old_end; ++it) {
        while (old_it != old_end && old_it->j < it->j) ++old_it;
        if (old_it != old_end && old_it->j == it->j) *it = *old_it;
      }
    }
  }
  new_offsets[n] = static_cast<int>(new_entries.size());
  offsets_ = std::move(new_offsets);
  entries_ = std::move(new_entries);
  reference_ = x;
  for (std::size_t i = 0; i < n; ++i) reference_[i].z() += images[i] * length_;
  drift_.setZero();
  drift_step_.setZero();
  ++builds_;
}

}  // namespace pipeflow::dem
