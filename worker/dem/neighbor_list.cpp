#include "dem/neighbor_list.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "dem/cell_grid.h"

namespace pipeflow::dem {

void NeighborList::configure(double extent, double length, double contact_distance, double skin) {
  extent_ = extent;
  length_ = length;
  cutoff_ = contact_distance + skin;
  skin_half_sq_ = 0.25 * skin * skin;
  reference_.clear();  // forces a build
}

void NeighborList::size_cells(std::size_t bodies) {
  const double cell = bounded_cell_size(2.0 * extent_, length_, cutoff_, bodies);
  nxy_ = static_cast<int>(cells_across(2.0 * extent_, cell));
  cell_xy_ = 2.0 * extent_ / nxy_;
  // Fewer than three layers become one: one layer holding everything is exact and simplest.
  nz_ = static_cast<int>(layers_along(length_, cell));
  cell_z_ = length_ / nz_;
  z_offsets_ = nz_ == 1 ? std::vector<int>{0} : std::vector<int>{-1, 0, 1};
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
  // Clamped before the conversion, which a body flung far away would overflow.
  auto index = [](double position, double cell, int cells) {
    return static_cast<int>(std::clamp(std::floor(position / cell), 0.0, cells - 1.0));
  };
  return {index(p.x() + extent_, cell_xy_, nxy_), index(p.y() + extent_, cell_xy_, nxy_),
          index(p.z(), cell_z_, nz_)};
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
  move_drift_point(check);
  return exceeds_skin(check);
}

void NeighborList::move_drift_point(const DriftCheck& check) {
  if (check.count_ == 0) return;
  const Eigen::Vector3d mean = check.sum_ / static_cast<double>(check.count_);
  drift_step_ = mean - drift_;
  drift_ = mean;
}

void NeighborList::sort_by_cell(const std::vector<Eigen::Vector3d>& x) {
  const std::size_t n = x.size();
  size_cells(n);
  // A counting sort: stable, so that the bodies of a cell keep their order.
  cell_start_.assign(cells() + 1, 0);
  body_cell_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto [cx, cy, cz] = cell_coordinates(x[i]);
    body_cell_[i] = static_cast<int>(cell_index(cx, cy, cz));
    ++cell_start_[body_cell_[i] + 1];
  }
  for (std::size_t c = 0; c < cells(); ++c) cell_start_[c + 1] += cell_start_[c];
  cell_bodies_.resize(n);
  std::vector<int> next(cell_start_.begin(), cell_start_.end() - 1);
  for (std::size_t i = 0; i < n; ++i) cell_bodies_[next[body_cell_[i]]++] = static_cast<int>(i);
}

std::vector<int> NeighborList::spatial_order(const std::vector<Eigen::Vector3d>& x) {
  sort_by_cell(x);
  return cell_bodies_;
}

void NeighborList::reorder(const std::vector<int>& order) {
  const std::size_t n = order.size();
  if (offsets_.size() == n + 1) renumber_pairs(order);  // else never built: no history to keep
  // Body k of the new numbering is the k-th of the grid's runs.
  std::vector<int> cells(n);
  for (std::size_t k = 0; k < n; ++k) cells[k] = body_cell_[order[k]];
  body_cell_.swap(cells);
  std::iota(cell_bodies_.begin(), cell_bodies_.end(), 0);
  in_cell_order_ = true;
}

void NeighborList::renumber_pairs(const std::vector<int>& order) {
  const std::size_t n = order.size();
  std::vector<int> renumbered(n);
  for (std::size_t k = 0; k < n; ++k) renumbered[order[k]] = static_cast<int>(k);
  // Each touching pair under its lower new number; only touching pairs carry a history, the others
  // start from zero when they touch again. Seen from the other body, the shear points the other way.
  auto renumber = [&](std::size_t i, const Entry& e) {
    const int a = renumbered[i], b = renumbered[e.j];
    return a < b ? std::pair{a, Entry{b, true, e.shear}} : std::pair{b, Entry{a, true, -e.shear}};
  };
  std::vector<int> new_offsets(n + 1, 0);
  for (std::size_t i = 0; i < n; ++i)
    for (int k = offsets_[i]; k < offsets_[i + 1]; ++k)
      if (entries_[k].touching) ++new_offsets[renumber(i, entries_[k]).first + 1];
  for (std::size_t i = 0; i < n; ++i) new_offsets[i + 1] += new_offsets[i];
  std::vector<Entry> new_entries(new_offsets[n]);
  std::vector<int> next(new_offsets.begin(), new_offsets.end() - 1);
  for (std::size_t i = 0; i < n; ++i)
    for (int k = offsets_[i]; k < offsets_[i + 1]; ++k)
      if (entries_[k].touching) {
        const auto [first, entry] = renumber(i, entries_[k]);
        new_entries[next[first]++] = entry;
      }
  for (std::size_t i = 0; i < n; ++i)
    std::sort(new_entries.begin() + new_offsets[i], new_entries.begin() + new_offsets[i + 1],
              [](const Entry& p, const Entry& q) { return p.j < q.j; });
  offsets_ = std::move(new_offsets);
  entries_ = std::move(new_entries);
}

void NeighborList::build(const std::vector<Eigen::Vector3d>& x, const std::vector<int>& images) {
  begin_build(x, 1);
  build_part(x, 0, 0, x.size());
  end_build(x, images);
}

std::vector<int> NeighborList::begin_build(const std::vector<Eigen::Vector3d>& x, std::size_t parts) {
  // Each cell's bodies in one run of cell_bodies_, not a linked list: the bodies are in the grid's order
  // (SimulationState::renumber_bodies), so the run is read in sequence, as are the bodies it names.
  sort_by_cell(x);
  in_cell_order_ = true;
  for (std::size_t k = 0; k < cell_bodies_.size() && in_cell_order_; ++k)
    in_cell_order_ = cell_bodies_[k] == static_cast<int>(k);
  parts_.resize(parts);
  return in_cell_order_ ? std::vector<int>{} : cell_bodies_;
}

void NeighborList::build_part(const std::vector<Eigen::Vector3d>& x, std::size_t part, std::size_t first,
                              std::size_t end) {
  const double cutoff_sq = cutoff_ * cutoff_;
  const bool keep_history = offsets_.size() == x.size() + 1;
  Part& out = parts_[part];
  out.first = first;
  out.offsets.assign(end - first + 1, 0);
  out.entries.clear();
  for (std::size_t i = first; i < end; ++i) {
    const int begin = static_cast<int>(out.entries.size());
    out.offsets[i - first] = begin;
    const int cell = body_cell_[i];
    const int cx = cell % nxy_, cy = cell / nxy_ % nxy_, cz = cell / (nxy_ * nxy_);
    // The neighbouring cells of a row are one run of cell_bodies_: with a few bodies each, they cost less
    // read as one run than cell by cell.
    const int x_first = std::max(0, cx - 1), x_last = std::min(nxy_ - 1, cx + 1);
    for (int dz : z_offsets_) {
      const int iz = (cz + dz + nz_) % nz_;
      for (int iy = std::max(0, cy - 1); iy <= std::min(nxy_ - 1, cy + 1); ++iy) {
        const int run_end = cell_start_[cell_index(x_last, iy, iz) + 1];
        int run_begin = cell_start_[cell_index(x_first, iy, iz)];
        // Each pair once, j > i: bodies in the grid's order are their own places in the runs, so a run's
        // bodies up to i need not be looked at (half the candidates).
        if (in_cell_order_) run_begin = std::max(run_begin, static_cast<int>(i) + 1);
        for (int k = run_begin; k < run_end; ++k) {
          const int j = cell_bodies_[k];
          if (j <= static_cast<int>(i)) continue;
          Eigen::Vector3d d = x[i] - x[j];
          d.z() = wrap_axial(d.z(), length_);
          if (d.squaredNorm() < cutoff_sq) out.entries.push_back({j, false, Eigen::Vector3d::Zero()});
        }
      }
    }
    std::sort(out.entries.begin() + begin, out.entries.end(), [](const Entry& a, const Entry& b) { return a.j < b.j; });
    if (keep_history) {
      // Both lists of i are sorted by j: carry the contact state of pairs that stay listed.
      auto old_it = entries_.begin() + offsets_[i];
      const auto old_end = entries_.begin() + offsets_[i + 1];
      for (auto it = out.entries.begin() + begin; it != out.entries.end() && old_it != old_end; ++it) {
        while (old_it != old_end && old_it->j < it->j) ++old_it;
        if (old_it != old_end && old_it->j == it->j) *it = *old_it;
      }
    }
  }
  out.offsets[end - first] = static_cast<int>(out.entries.size());
}

void NeighborList::end_build(const std::vector<Eigen::Vector3d>& x, const std::vector<int>& images) {
  const std::size_t n = x.size();
  if (parts_.size() == 1) {  // one part is the whole list
    std::swap(offsets_, parts_[0].offsets);
    std::swap(entries_, parts_[0].entries);
  } else {
    offsets_.resize(n + 1);
    std::size_t total = 0;
    for (const Part& part : parts_) total += part.entries.size();
    entries_.resize(total);
    int base = 0;
    for (const Part& part : parts_) {
      const std::size_t bodies = part.offsets.size() - 1;
      for (std::size_t k = 0; k < bodies; ++k) offsets_[part.first + k] = base + part.offsets[k];
      std::copy(part.entries.begin(), part.entries.end(), entries_.begin() + base);
      base += static_cast<int>(part.entries.size());
    }
  }
  offsets_[n] = static_cast<int>(entries_.size());
  parts_.clear();  // with the old list, in one part: a run holds one list, and the second only while building
  reference_ = x;
  for (std::size_t i = 0; i < n; ++i) reference_[i].z() += images[i] * length_;
  drift_.setZero();
  drift_step_.setZero();
  ++builds_;
}

}  // namespace pipeflow::dem
