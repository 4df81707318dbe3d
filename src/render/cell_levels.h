#pragma once
// The bytes CellSkipper::occupied points at: a CellOccupancy's cells, each empty one with how
// far the empty space around it reaches (empty_space.h's encoding), so one lookup tells a ray
// both whether its cell is empty and how large an empty cube of cells it may leave at once.
// Built per render, like the occupancy it copies (a byte a cell: 32k at 256^3).
#include <cstdint>
#include <vector>

#include "dasray/macrocell_grid.h"
#include "dasray/octant_ranges.h"

namespace dasray {

// Three zero bytes follow the last cell, as in CellOccupancy: the packet core reads a cell's
// byte with a 32-bit gather.
std::vector<std::uint8_t> cell_levels(const MacrocellGrid& grid, const CellOccupancy& occupancy);

// The bytes CellSkipper::octants points at: for each occupied cell, bit o set where octant o is
// occupied by CellOccupancy's test on the octant's range under `rule` (iso: the range holds the
// isovalue, where a first-hit crossing can lie; fixed: some value in it classifies with non-zero
// opacity in `table`); 0 for the others. An octant that holds no voxel is empty. Padded like
// cell_levels for the packet core's 32-bit gather.
std::vector<std::uint8_t> occupied_octants(const OctantRanges& octants, const CellOccupancy& occupancy,
                                           const TfTable& table, const SkipRule& rule);

}  // namespace dasray
