#include "dasray/macrocell_grid.h"


#include <algorithm>
#include <cmath>
#include <limits>

#include "dasray/sampling.h"
#include "preprocess/range_occupancy.h"
#include "util/parallel.h"

namespace dasray {
namespace {

int cells_along(std::int64_t voxels) {
  // Positions clamp to [0, n - 1], so the last cell is the one holding n - 1.
  return static_cast<int>(((voxels - 1) >> MacrocellGrid::kCellShift) + 1);
}

template <class T>
MacrocellGrid::Range block_range(const GridView<T>& g, int cx, int cy, int cz) {
  constexpr int s = MacrocellGrid::kCellSize;
  const int i0 = std::max(cx * s - 1, 0), i1 = std::min(cx * s + s + 1, g.nx - 1);
  const int j0 = std::max(cy * s - 1, 0), j1 = std::min(cy * s + s + 1, g.ny - 1);
  const int k0 = std::max(cz * s - 1, 0), k1 = std::min(cz * s + s + 1, g.nz - 1);
  T lo = std::numeric_limits<T>::max(), hi = std::numeric_limits<T>::lowest();
  bool nan = false;
  for (int k = k0; k <= k1; ++k)
    for (int j = j0; j <= j1; ++j) {
      const T* row = g.voxels + g.stride_y * j + g.stride_z * k;
      for (int i = i0; i <= i1; ++i) {
        const T v = row[i];
        if constexpr (std::is_floating_point_v<T>) nan |= std::isnan(v);
        lo = v < lo ? v : lo;
        hi = v > hi ? v : hi;
      }
    }
  if (nan) return {-INFINITY, INFINITY};
  return {static_cast<float>(lo), static_cast<float>(hi)};
}

}  // namespace

MacrocellGrid::MacrocellGrid(const Volume& volume)
    : cells_x_(cells_along(volume.dims().x)),
      cells_y_(cells_along(volume.dims().y)),
      cells_z_(cells_along(volume.dims().z)),
      dims_(volume.dims()) {
  ranges_.resize(std::size_t(cells_x_) * cells_y_ * cells_z_);
  visit_scalar(volume.type(), [&](auto tag) {
    using T = decltype(tag);
    const GridView<T> grid(volume);
    parallel_for_each(0, cells_z_ * cells_y_, [&](int row) {
      const int cy = row % cells_y_, cz = row / cells_y_;
      for (int cx = 0; cx < cells_x_; ++cx) ranges_[index(cx, cy, cz)] = block_range(grid, cx, cy, cz);
    });
  });
}

CellOccupancy::CellOccupancy(const MacrocellGrid& grid, const TfTable& table, const SkipRule& rule) {
  const RangeOccupancy test(table, rule);
  // Three zero bytes after the last cell: the packet core reads a cell's byte with a 32-bit gather.
  occupied_.resize(grid.cell_count() + 3);
  const auto& ranges = grid.ranges();
  for (std::size_t c = 0; c < ranges.size(); ++c) occupied_[c] = test.occupied(ranges[c]) ? 1 : 0;
}

std::size_t CellOccupancy::occupied_count() const {
  return static_cast<std::size_t>(std::count(occupied_.begin(), occupied_.end(), std::uint8_t{1}));
}

}  // namespace dasray
