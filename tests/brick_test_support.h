#pragma once
// A sort-last render in one process: every brick rendered on its own from a copy of its
// voxels, composited in visibility order (what dasray-mpi does across ranks).
#include <algorithm>
#include <vector>

#include "dasray/brick.h"
#include "dasray/render.h"
#include "dasray/sort_last.h"

namespace dasray::test {

inline RenderResult render_in_bricks(const Volume& v, const TransferFunction& tf, const RenderParams& p,
                                     const KdTree& tree, int apron) {
  const std::size_t pixels = std::size_t(p.width) * p.height;
  std::vector<RenderResult> parts(tree.leaves.size());
  for (std::size_t i = 0; i < tree.leaves.size(); ++i) {
    if (tree.leaves[i].empty()) {
      parts[i].image = {p.width, p.height, 4, std::vector<float>(pixels * 4, 0.0f)};
      parts[i].depth_mm.assign(pixels, INFINITY);
      continue;
    }
    RenderParams q = p;
    q.brick = brick_region(v, tree.leaves[i], apron);
    parts[i] = render(copy_box(v, q.brick->stored), tf, q);
  }
  const GridPlacement grid = placement_of(v);
  const std::vector<int> order =
      visibility_order(tree, fitted_camera(p.camera, grid, p.width, p.height), p.camera.orthographic, grid);
  std::vector<const float*> fragments;
  for (int i : order) fragments.push_back(parts[i].image.pixels.data());
  RenderResult out;
  out.image = {p.width, p.height, 4, std::vector<float>(pixels * 4)};
  composite_fragments(fragments, pixels, fragment_blend(p.mode), out.image.pixels.data());
  out.depth_mm.assign(pixels, INFINITY);
  for (const RenderResult& r : parts)
    for (std::size_t i = 0; i < pixels; ++i) out.depth_mm[i] = std::min(out.depth_mm[i], r.depth_mm[i]);
  return out;
}

// Largest difference of the 8-bit RGB images (over black) of two renders.
inline int max_lsb_difference(const ImageF& a, const ImageF& b) {
  const Image8 x = to_rgb8(a), y = to_rgb8(b);
  int worst = 0;
  for (std::size_t i = 0; i < x.pixels.size(); ++i) worst = std::max(worst, std::abs(int(x.pixels[i]) - int(y.pixels[i])));
  return worst;
}

}  // namespace dasray::test
