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
#include <cstdint>
#include <vector>

#include "dasray/sampling.h"
#include "dasray/volume.h"

namespace dasray {

class DasBoundGrid {
 public:
  static constexpr int kBlockShift = 1;
  static constexpr int kBlock = 1 << kBlockShift;
  static constexpr float kReach = 8.0f;  // longest step the bounded rule takes, voxels

  DasBoundGrid() = default;
  explicit DasBoundGrid(const Volume& volume);

  bool empty() const { return bounds_.empty(); }
  Dims voxel_dims() const { return dims_; }
  // (Dx, Dy, Dz) of the block holding index-space position p (clamped to the grid): the rate
  // of change along an index direction u there is at most |u_x| Dx + |u_y| Dy + |u_z| Dz.
  Vec3f at(Vec3f p) const {
    const int bx = block_of(p.x, max_x_), by = block_of(p.y, max_y_), bz = block_of(p.z, max_z_);
    return bounds_[std::size_t(bx) + std::size_t(bx_) * (std::size_t(by) + std::size_t(by_) * std::size_t(bz))];
  }

 private:
  static int block_of(float x, float max) {
    x = x < 0.0f ? 0.0f : (x > max ? max : x);
    return static_cast<int>(x) >> kBlockShift;
  }
  std::vector<Vec3f> bounds_;
  int bx_ = 0, by_ = 0, bz_ = 0;
  float max_x_ = 0, max_y_ = 0, max_z_ = 0;
  Dims dims_;
};

}  // namespace dasray
