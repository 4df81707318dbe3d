#pragma once
// The value range of each 4^3 octant of every macrocell, for the crossing modes (iso): a ray
// inside an occupied 8^3 cell looks at the octant it is in, and leaves at once an octant whose
// range excludes the isovalue, so it steps through at most 4^3 voxels of a cell that merely
// holds the isovalue somewhere else. Octant (hx, hy, hz) of cell c spans the positions
// [8c + 4h, 8c + 4h + 4) on each axis, and its range covers voxels 8c + 4h - 1 .. 8c + 4h + 5:
// the one-voxel margin MacrocellGrid keeps, for the same reason (a sample rounded across a face
// still reads inside the range, and so does the first lattice sample past the octant's exit).
// View-, TF- and isovalue-independent: built once per volume (PreparedVolume), 64 bytes a cell
// (2 MiB at 256^3, 16 MiB at 512^3), and only by renders that read it.
#include <cstddef>
#include <vector>

#include "dasray/macrocell_grid.h"
#include "dasray/volume.h"

namespace dasray {

class OctantRanges {
 public:
  OctantRanges() = default;
  // A NaN voxel makes its octants unbounded ({-inf, +inf}); an octant that holds no voxel (past
  // the volume's last one) has the empty range {+inf, -inf}.
  explicit OctantRanges(const Volume& volume);

  // Octant h_x + 2 h_y + 4 h_z of cell `cell` (MacrocellGrid::index).
  const MacrocellGrid::Range& range(std::size_t cell, int octant) const { return ranges_[8 * cell + std::size_t(octant)]; }
  std::size_t cell_count() const { return ranges_.size() / 8; }

 private:
  std::vector<MacrocellGrid::Range> ranges_;
};

}  // namespace dasray
