#pragma once
// The cell size of a grid that bins bodies in a pipe (the neighbour list, the random placement): cells
// at least as wide as the distance searched, so that a pair closer than it lies in neighbouring cells,
// and no more cells than the bodies need, so that a few bodies in a wide or long pipe take memory and
// time by their number, not by the pipe's volume.
#include <algorithm>
#include <cmath>
#include <cstddef>

namespace pipeflow::dem {

// A grid has at most kCellsPerBody cells per body, and kMinCells whatever the count: the cells (4 bytes
// each) then take less memory than the bodies themselves. An ordinary packing needs fewer (about 1.9/Vf
// per body for cells one diameter wide), so only a sparse scene's cells grow.
inline constexpr double kCellsPerBody = 32;
inline constexpr double kMinCells = 4096;

// Cells across a width (at least one; the last cell takes the remainder) and along the length (fewer
// than three layers become one, which holds everything along z).
inline double cells_across(double width, double cell) { return std::max(1.0, std::floor(width / cell)); }
inline double layers_along(double length, double cell) {
  const double layers = std::floor(length / cell);
  return layers < 3 ? 1 : layers;
}

// The cell size, at least min_cell, for `bodies` bodies in a width x width x length box.
inline double bounded_cell_size(double width, double length, double min_cell, std::size_t bodies) {
  const double budget = std::max(kMinCells, kCellsPerBody * static_cast<double>(bodies));
  auto cells = [&](double cell) {
    const double across = cells_across(width, cell);
    return across * across * layers_along(length, cell);
  };
  if (cells(min_cell) <= budget) return min_cell;
  double cell = std::max(min_cell, std::cbrt(width * width * length / budget));
  while (cells(cell) > budget) cell *= 1.25;  // one side already a single cell: the others need more
  return cell;
}

}  // namespace pipeflow::dem
