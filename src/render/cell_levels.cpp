#include "render/cell_levels.h"

#include <algorithm>

#include "preprocess/range_occupancy.h"
#include "render/empty_space.h"

namespace dasray {

namespace {

// One erosion of the empty set by the 3x3x3 cube, as three passes of a 3-wide AND (the cube
// is separable); cells outside the grid count as empty. Whole rows at a time, so the passes
// vectorise (at 512^3: 3 ms, against 12 ms for the per-cell loop it replaced).
void erode(std::vector<std::uint8_t>& empty, std::vector<std::uint8_t>& scratch, int nx, int ny, int nz) {
  const std::size_t row = std::size_t(nx), slice = row * std::size_t(ny);
  std::uint8_t* e = empty.data();
  scratch = empty;
  const std::uint8_t* s = scratch.data();
  for (std::size_t r = 0; r < std::size_t(ny) * std::size_t(nz); ++r) {  // along x, row by row
    std::uint8_t* out = e + r * row;
    const std::uint8_t* in = s + r * row;
    for (int x = 1; x + 1 < nx; ++x) out[x] = in[x - 1] & in[x] & in[x + 1];
    if (nx > 1) {
      out[0] = in[0] & in[1];
      out[nx - 1] = in[nx - 2] & in[nx - 1];
    }
  }
  // Along y and z: a cell ANDs the rows (or slices) before and after it.
  const auto pass = [&](std::size_t stride, int n, std::size_t outer_stride, std::size_t outer) {
    scratch = empty;
    const std::uint8_t* before = scratch.data();
    for (std::size_t o = 0; o < outer; ++o)
      for (int i = 0; i < n; ++i) {
        std::uint8_t* out = e + o * outer_stride + std::size_t(i) * stride;
        const std::uint8_t* in = before + o * outer_stride + std::size_t(i) * stride;
        if (i > 0)
          for (std::size_t x = 0; x < stride; ++x) out[x] &= in[x - stride];
        if (i + 1 < n)
          for (std::size_t x = 0; x < stride; ++x) out[x] &= in[x + stride];
      }
  };
  pass(row, ny, slice, std::size_t(nz));
  pass(slice, nz, slice * std::size_t(nz), 1);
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

std::vector<std::uint8_t> occupied_octants(const OctantRanges& octants, const CellOccupancy& occupancy,
                                           const TfTable& table, const SkipRule& rule) {
  const RangeOccupancy test(table, rule);
  const std::size_t cells = octants.cell_count();
  std::vector<std::uint8_t> bits(cells + 3, 0);
  for (std::size_t c = 0; c < cells; ++c) {
    if (!occupancy.occupied(c)) continue;
    std::uint8_t b = 0;
    for (int o = 0; o < 8; ++o)
      if (test.occupied(octants.range(c, o))) b = static_cast<std::uint8_t>(b | (1u << o));
    bits[c] = b;
  }
  return bits;
}

}  // namespace dasray
