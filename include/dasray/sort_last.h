#pragma once
// Sort-last compositing of partial images (docs/DISTRIBUTED.md): each brick's premultiplied
// RGBA fragment of a pixel, blended in the visibility order of the bricks.
#include <cstddef>
#include <span>

#include "dasray/brick.h"
#include "dasray/render.h"
#include "dasray/transfer_function.h"

namespace dasray {

// How a mode's fragments combine: front-to-back "over" (fixed, iso, das, das-iso), or the
// per-channel maximum for mip (order-free: the max of clamped intensities is the clamped max).
enum class FragmentBlend { over, max };
FragmentBlend fragment_blend(RenderMode mode);

// acc = acc (in front) blended with `back`, over `pixels` RGBA pixels. "over" is associative,
// so blending in any grouping that keeps the order gives the same image up to rounding.
void blend_behind(float* acc, const float* back, std::size_t pixels, FragmentBlend blend);

// Blends fragments given front to back into `out` (pixels x 4 floats, overwritten).
void composite_fragments(std::span<const float* const> front_to_back, std::size_t pixels, FragmentBlend blend,
                         float* out);

// The cost grid that balances a k-d split by what the transfer function shows: each cell of
// `cell`^3 voxels of `volume` costs its voxels of non-zero opacity plus `empty_weight` times the
// others. For a coarse proxy of a larger grid (one proxy voxel per cell), call it with cell 1
// and rescale_cost().
CostGrid visible_cost(const Volume& volume, const TransferFunction& tf, int cell = 8, double empty_weight = 0.05);
// The same cells read as cells of `cell` voxels of a grid of `dims` (ceil(dims / cell) must be
// the grid's cell counts); costs scale with the voxels per cell. Throws argument otherwise.
CostGrid rescale_cost(const CostGrid& coarse, Dims dims, int cell);

}  // namespace dasray
