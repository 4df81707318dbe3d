#pragma once
// Sort-last, data-parallel rendering (docs/DISTRIBUTED.md): a k-d split of a volume's voxel
// grid into bricks, the apron each brick needs, the visibility order of the bricks from an
// eye, and the region a brick render is told about (RenderParams::brick).
//
// Conventions: a VoxelBox is a half-open range of voxel indices [lo, hi) per axis. In index
// space (voxel centres at integers) it owns the box [lo - 0.5, hi - 0.5): neighbouring bricks
// share a face half-way between voxel centres, and every point of the volume's box belongs to
// exactly one brick (the outer faces of the volume's box are the bricks' outer faces).
#include <array>
#include <cstdint>
#include <vector>

#include "dasray/camera.h"
#include "dasray/vec.h"
#include "dasray/volume.h"

namespace dasray {

struct VoxelBox {
  std::array<std::int64_t, 3> lo{0, 0, 0}, hi{0, 0, 0};
  std::int64_t extent(int axis) const { return hi[axis] - lo[axis]; }
  std::int64_t voxel_count() const { return extent(0) * extent(1) * extent(2); }
  bool empty() const { return extent(0) <= 0 || extent(1) <= 0 || extent(2) <= 0; }
  bool operator==(const VoxelBox&) const = default;
};

// What a brick render needs to know of the whole (RenderParams::brick). The volume passed to
// render() then holds the voxels `stored` of a grid of `global_dims` whose voxel (0,0,0) sits
// at `global_origin_mm` (its spacing and direction are the brick volume's own); rays are cut to
// the owned box, and the fixed, mip and iso modes place their samples on the global lattice
// with the global jitter, so each sample is taken by exactly one brick, where and as the
// single-process render takes it (bit for bit, when `stored` covers the owned box plus
// brick_apron() voxels). The result is the brick's premultiplied partial image: composite
// the bricks front to back (composite_fragments), or by maximum for mip.
//
// das and das-iso start their step chain afresh at the brick's entry face (the chain of eq. 9
// cannot be resumed without the previous brick's last sample), so their partial images differ
// from the single-process render where a chain crosses a face: docs/DISTRIBUTED.md measures it.
// Early termination works per brick (the opacity in front is not known), so it is exact only
// when off; with it on, each brick stops once it is opaque by itself.
struct BrickRegion {
  Dims global_dims{};
  Vec3 global_origin_mm{0, 0, 0};
  VoxelBox owned;   // the voxels this brick owns, global indices
  VoxelBox stored;  // the voxels the brick volume holds: owned plus apron, clipped to the grid
  // The whole volume's value range: the classification table is built over it, as the
  // single-process render builds it.
  double value_min = 0, value_max = 0;
};

// The voxels `box` of `volume` as a volume of their own (origin moved to the box's first
// voxel; spacing, direction and type kept). Throws argument when the box leaves the grid.
Volume copy_box(const Volume& volume, const VoxelBox& box);

// The region of a brick owning `owned` of `whole`'s grid with `apron` voxels around it.
BrickRegion brick_region(const Volume& whole, const VoxelBox& owned, int apron);

// Apron (voxels on each side) that makes a brick render equal the single-process one:
// trilinear samples read one voxel past the owned box, and central differences (of the field
// or in the gradient table) one more; an iso bracket starts up to one step before the face.
int brick_apron(double step_voxels, bool iso_mode);

// `owned` grown by `apron` on every side and clipped to [0, dims).
VoxelBox grow_box(const VoxelBox& owned, int apron, Dims dims);

// A k-d tree over the voxel grid whose leaves are the bricks. Leaves are numbered left to
// right (low coordinates first), so every subtree holds a contiguous range of leaf numbers:
// leaf i is rank i's brick.
struct KdNode {
  int axis = -1;            // -1: a leaf
  std::int64_t split = 0;   // left child owns voxels < split on `axis`, the right child the rest
  int left = -1, right = -1;  // node indices
  int first_leaf = 0, leaf_count = 1;
};

struct KdTree {
  std::vector<KdNode> nodes;      // nodes[0] is the root
  std::vector<VoxelBox> leaves;   // leaves[i]: brick i
  Dims dims{};
};

// Work per macrocell, used to balance the split: one per voxel the transfer function can
// show (occupied cells), `empty_weight` per voxel elsewhere, so bricks are balanced by the
// visible voxels and empty air still costs a little (rays cross it).
struct CostGrid {
  Dims dims{};           // voxel dims
  int cell = 8;          // cell edge in voxels
  int cells_x = 0, cells_y = 0, cells_z = 0;
  std::vector<double> cost;  // per cell, x fastest
};
// Uniform cost: the split then balances voxel counts.
CostGrid uniform_cost(Dims dims);

// Splits `dims` into `count` bricks (1..65536): each node splits its longest axis so the
// cost on each side is proportional to the leaves it gets (floor(n/2) left). A brick may be
// thin (down to one voxel) and, when count exceeds the voxels along the axes, empty.
// Throws argument on a bad count or a grid of other dims.
KdTree kd_split(const CostGrid& cost, int count);

// The visibility order of the leaves seen from `eye_index` (a point in index space, any
// position, inside the volume too) or, with `orthographic`, along the view direction
// `view_index` (an eye at infinity): front to back for every ray. At each node the child on
// the eye's side comes first; for an eye on a split plane either order is right (no ray from
// it crosses the plane).
std::vector<int> visibility_order(const KdTree& tree, Vec3 eye_index, bool orthographic, Vec3 view_index);

// The grid a brick belongs to, as far as cameras care: the whole volume's dims and placement.
struct GridPlacement {
  Dims dims{};
  Vec3 origin_mm{0, 0, 0}, spacing_mm{1, 1, 1};
  Mat3 direction = Mat3::identity();
};
GridPlacement placement_of(const Volume& volume);
// The camera the single-process render fits to the whole volume.
Camera fitted_camera(const CameraParams& params, const GridPlacement& grid, int width, int height);
// visibility_order() for that camera: its eye (perspective) or view direction (orthographic)
// taken into the grid's index space.
std::vector<int> visibility_order(const KdTree& tree, const Camera& camera, bool orthographic, const GridPlacement& grid);

}  // namespace dasray
