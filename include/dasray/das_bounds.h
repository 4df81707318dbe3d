#pragma once
// The data the bounded DAS rule needs per block of the volume, built once per volume like
// the gradient table: an upper bound on how fast the trilinear field can change.
//
// Inside one trilinear cell, d f / d x is the bilinear blend of the cell's four forward
// differences along x, so |d f / d x| <= Dx, the largest of them (likewise y, z), and along
// an index-space direction u, |grad f . u| <= |u_x| Dx + |u_y| Dy + |u_z| Dz. A block stores
// (Dx, Dy, Dz) over the cells whose lower corner lies in its 2^3 voxels, so the bound holds at
// every point of the block; a ray sums it over the blocks it crosses (ChangeBound in
// src/render/das_bounded_rule.h). Positions clamp to the grid as sampling does; the field is
// constant outside along the clamped axis, so the bound holds there too. A NaN voxel makes its
// blocks unbounded.
//
// Coarser levels of it let the step rule settle most steps with one load a level instead of
// that walk (LevelBound there): level k groups the blocks into superblocks of
// S = 2^(k+1) voxels a side and stores, per superblock, the per-axis maxima over it and its 26
// neighbours. A point within S voxels of p on every axis lies in p's superblock or a
// neighbour, so around(p, k) bounds the rate anywhere in that reach of p.
#include <cstdint>
#include <vector>

#include "dasray/sampling.h"
#include "dasray/volume.h"

namespace dasray {

class DasBoundGrid {
 public:
  static constexpr int kBlockShift = 1;
  static constexpr int kBlock = 1 << kBlockShift;
  static constexpr int kLevels = 3;
  // Level k's reach: voxels from p on each axis within which around(p, k) holds (2, 4, 8).
  static constexpr float level_reach(int k) { return float(kBlock << k); }
  static constexpr float kReach = float(kBlock << (kLevels - 1));  // level_reach(kLevels - 1): the longest step, voxels

  DasBoundGrid() = default;
  explicit DasBoundGrid(const Volume& volume);

  bool empty() const { return bounds_.empty(); }
  Dims voxel_dims() const { return dims_; }
  // (Dx, Dy, Dz) of the block holding index-space position p (clamped to the grid): the rate
  // of change along an index direction u there is at most |u_x| Dx + |u_y| Dy + |u_z| Dz.
  Vec3f at(Vec3f p) const {
    const int bx = block_of(p.x, max_x_, kBlockShift), by = block_of(p.y, max_y_, kBlockShift),
              bz = block_of(p.z, max_z_, kBlockShift);
    return bounds_[std::size_t(bx) + std::size_t(levels_[0].nx) * (std::size_t(by) + std::size_t(levels_[0].ny) * std::size_t(bz))];
  }
  // (Dx, Dy, Dz) bounding the rate of change at every point within level_reach(k) voxels of
  // the index-space position p on each axis (p clamped to the grid): along an index
  // direction u it is at most |u_x| Dx + |u_y| Dy + |u_z| Dz there.
  Vec3f around(Vec3f p, int k) const {
    const Level& l = levels_[k];
    const int bx = block_of(p.x, max_x_, l.shift), by = block_of(p.y, max_y_, l.shift),
              bz = block_of(p.z, max_z_, l.shift);
    return l.bounds[std::size_t(bx) + std::size_t(l.nx) * (std::size_t(by) + std::size_t(l.ny) * std::size_t(bz))];
  }

 private:
  struct Level {
    std::vector<Vec3f> bounds;
    int nx = 0, ny = 0, nz = 0, shift = 0;
  };
  static int block_of(float x, float max, int shift) {
    x = x < 0.0f ? 0.0f : (x > max ? max : x);
    return static_cast<int>(x) >> shift;
  }
  std::vector<Vec3f> bounds_;  // per block
  Level levels_[kLevels];      // level 0 has the blocks' own dims
  float max_x_ = 0, max_y_ = 0, max_z_ = 0;
  Dims dims_;
};

}  // namespace dasray
