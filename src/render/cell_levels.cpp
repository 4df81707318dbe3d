#include "render/cell_levels.h"

#include <algorithm>

#include "render/empty_space.h"

namespace dasray {

namespace {

// One erosion of the empty set by the 3x3x3 cube, as three passes of a 3-wide minimum (the
// cube is separable); cells outside the grid count as empty.
void erode(std::vector<std::uint8_t>& empty, std::vector<std::uint8_t>& scratch, int nx, int ny, int nz) {
  const std::size_t stride[3] = {1, std::size_t(nx), std::size_t(nx) * std::size_t(ny)};
  const int n[3] = {nx, ny, nz};
  for (int axis = 0; axis < 3; ++axis) {
    scratch = empty;
    for (int z = 0; z < nz; ++z)
      for (int y = 0; y < ny; ++y)
        for (int x = 0; x < nx; ++x) {
          const int at[3] = {x, y, z};
          const std::size_t c = x + stride[1] * y + stride[2] * z, s = stride[axis];
          std::uint8_t e = scratch[c];
          if (at[axis] > 0) e &= scratch[c - s];
          if (at[axis] + 1 < n[axis]) e &= scratch[c + s];
          empty[c] = e;
        }
  }
}

}  // namespace

std::vector<std::uint8_t> cell_levels(const MacrocellGrid& grid, const CellOccupancy& occupancy) {
  const int nx = grid.cells_x(), ny = grid.cells_y(), nz = grid.cells_z();
  const std::size_t cells = grid.cell_count();
  // radius[c] = r: the cube of half-width r - 1 cells around c is empty (0: c is occupied).
  // Erosion k leaves the cells whose cube of half-width k is empty.
  std::vector<std::uint8_t> empty(cells), scratch, radius(cells);
  for (std::size_t c = 0; c < cells; ++c) empty[c] = radius[c] = occupancy.occupied(c) ? 0 : 1;
  const int limit = std::min({kMaxEmptyRadius, std::max({nx, ny, nz})});
  for (int r = 2; r <= limit; ++r) {
    erode(empty, scratch, nx, ny, nz);
    if (std::none_of(empty.begin(), empty.end(), [](std::uint8_t e) { return e != 0; })) break;
    for (std::size_t c = 0; c < cells; ++c) radius[c] = static_cast<std::uint8_t>(radius[c] + empty[c]);
  }
  std::vector<std::uint8_t> levels(cells + 3, 0);
  for (std::size_t c = 0; c < cells; ++c)
    levels[c] = radius[c] == 0 ? kCellOccupied : static_cast<std::uint8_t>(2 * radius[c]);
  return levels;
}

}  // namespace dasray
