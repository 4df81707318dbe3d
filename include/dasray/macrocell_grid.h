#pragma once
// Empty-space skipping, in two halves. MacrocellGrid is the view- and TF-independent half:
// the value range of every block of kCellSize^3 voxels, built once per volume (like the
// gradient table). CellOccupancy is the TF-dependent half: which cells can contribute under
// the current classification and isovalue, rebuilt for every render in microseconds.
#include <cstdint>
#include <vector>

#include "dasray/transfer_function.h"
#include "dasray/volume.h"

namespace dasray {

class MacrocellGrid {
 public:
  // 8^3 voxels a cell: small enough to hug a skull, large enough that a 256^3 volume has
  // 32k cells (a 256 KiB table that stays in L2) and a ray meets few cell boundaries.
  static constexpr int kCellSize = 8;
  static constexpr int kCellShift = 3;

  struct Range {
    float lo, hi;
  };

  MacrocellGrid() = default;
  // Cell (cx, cy, cz) spans index-space positions [8c, 8c + 8) on each axis (clamped to the
  // grid). Its range covers voxels 8c - 1 .. 8c + 9, one voxel wider on each side than
  // trilinear or nearest reconstruction anywhere in the cell can read, so rounding in a
  // ray's position near a face never reads a value outside it. A NaN voxel makes its cells
  // unbounded (never skipped).
  explicit MacrocellGrid(const Volume& volume);

  bool empty() const { return ranges_.empty(); }
  int cells_x() const { return cells_x_; }
  int cells_y() const { return cells_y_; }
  int cells_z() const { return cells_z_; }
  std::size_t cell_count() const { return ranges_.size(); }
  std::size_t index(int cx, int cy, int cz) const {
    return std::size_t(cx) + std::size_t(cells_x_) * (std::size_t(cy) + std::size_t(cells_y_) * std::size_t(cz));
  }
  const Range& range(int cx, int cy, int cz) const { return ranges_[index(cx, cy, cz)]; }
  const std::vector<Range>& ranges() const { return ranges_; }
  // Voxel dims the grid was built for (a render checks it matches its volume).
  Dims voxel_dims() const { return dims_; }

 private:
  std::vector<Range> ranges_;
  int cells_x_ = 0, cells_y_ = 0, cells_z_ = 0;
  Dims dims_;
};

// What makes a cell skippable depends on what the ray is looking for.
struct SkipRule {
  bool needs_opacity = true;   // composite modes: a cell with any opaque value is occupied
  bool needs_crossing = false; // iso / DAS modes: a cell whose range holds T is occupied
  float isovalue = 0;
};

// One byte a cell: 1 where a ray must sample, 0 where it may jump to the cell's exit.
// Opacity is tested over the classification table's index range with a prefix count of
// opaque entries, so the test is exact for the table the renderer reads.
class CellOccupancy {
 public:
  CellOccupancy() = default;
  CellOccupancy(const MacrocellGrid& grid, const TfTable& table, const SkipRule& rule);

  bool occupied(std::size_t cell) const { return occupied_[cell] != 0; }
  const std::uint8_t* data() const { return occupied_.data(); }
  std::size_t occupied_count() const;

 private:
  std::vector<std::uint8_t> occupied_;
};

}  // namespace dasray
