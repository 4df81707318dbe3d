#pragma once
// The occupancy test of one value range, shared by the 8^3 cells (CellOccupancy) and their 4^3
// octants (cell_levels.h occupied_octants), so both levels skip by the same rule.
#include <cmath>
#include <cstdint>
#include <vector>

#include "dasray/macrocell_grid.h"
#include "dasray/transfer_function.h"

namespace dasray {

class RangeOccupancy {
 public:
  // Opacity is tested over the classification table's index range with a prefix count of
  // opaque entries, so the test is exact for the table the renderer reads.
  RangeOccupancy(const TfTable& table, const SkipRule& rule) : table_(table), rule_(rule) {
    opaque_before_.assign(table.entries.size() + 1, 0);  // [i]: entries [0, i) with non-zero extinction
    for (std::size_t i = 0; i < table.entries.size(); ++i)
      opaque_before_[i + 1] = opaque_before_[i] + (table.entries[i].a > 0.0f ? 1 : 0);
  }

  // Whether a ray must sample where the values lie in r.
  bool occupied(const MacrocellGrid::Range& r) const {
    if (r.lo > r.hi) return false;                          // holds no voxel (an octant past the last one)
    if (std::isinf(r.lo) || std::isinf(r.hi)) return true;  // NaN voxels: {-inf, inf}
    if (rule_.needs_crossing && r.lo <= rule_.isovalue && rule_.isovalue <= r.hi) return true;
    // table.index is monotonic, so every value in [lo, hi] classifies into [index(lo), index(hi)].
    return rule_.needs_opacity && opaque_before_[table_.index(r.hi) + 1] - opaque_before_[table_.index(r.lo)] > 0;
  }

 private:
  const TfTable& table_;
  SkipRule rule_;
  std::vector<std::uint32_t> opaque_before_;
};

}  // namespace dasray
