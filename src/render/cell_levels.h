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

// The bytes CellSkipper::octants points at: for each occupied cell, bit o set where octant o's
// range holds the isovalue (a first-hit crossing can lie only there); 0 for the others. Padded
// like cell_levels for the packet core's 32-bit gather.
std::vector<std::uint8_t> crossing_octants(const OctantRanges& octants, const CellOccupancy& occupancy, float isovalue);

}  // namespace dasray
