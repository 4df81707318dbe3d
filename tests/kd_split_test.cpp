// The k-d split, the visibility order of its leaves and the fragment compositor, without MPI.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "dasray/brick.h"
#include "dasray/camera.h"
#include "dasray/sort_last.h"

namespace dasray {
namespace {

// The index-space boxes of the leaves: [lo - 0.5, hi - 0.5).
Box leaf_box(const VoxelBox& b) {
  return {{b.lo[0] - 0.5, b.lo[1] - 0.5, b.lo[2] - 0.5}, {b.hi[0] - 0.5, b.hi[1] - 0.5, b.hi[2] - 0.5}};
}

TEST(KdSplit, LeavesTileTheGridAndSubtreesAreContiguous) {
  const Dims d{37, 29, 23};
  for (int n : {1, 2, 3, 5, 7, 8, 64, 1000}) {
    const KdTree t = kd_split(uniform_cost(d), n);
    ASSERT_EQ(t.leaves.size(), std::size_t(n));
    std::int64_t voxels = 0;
    for (const VoxelBox& b : t.leaves) voxels += b.empty() ? 0 : b.voxel_count();
    EXPECT_EQ(voxels, d.voxel_count()) << n;
    for (const KdNode& node : t.nodes)
      if (node.axis >= 0) {
        EXPECT_EQ(t.nodes[node.left].first_leaf, node.first_leaf);
        EXPECT_EQ(t.nodes[node.right].first_leaf, node.first_leaf + t.nodes[node.left].leaf_count);
      }
  }
  // Balanced by voxel count: 4 bricks of a 64^3 grid hold a quarter each.
  for (const VoxelBox& b : kd_split(uniform_cost({64, 64, 64}), 4).leaves) EXPECT_EQ(b.voxel_count(), 64 * 64 * 16);
}

TEST(KdSplit, BalancesByCostNotVoxels) {
  // All the cost in the first 8 slabs along x: two bricks split it there, not at the middle.
  CostGrid g = uniform_cost({64, 16, 16});
  for (int c = 0; c < int(g.cost.size()); ++c)
    if (c % g.cells_x != 0) g.cost[c] = 0;
  const KdTree t = kd_split(g, 2);
  EXPECT_EQ(t.nodes[0].axis, 0);
  EXPECT_EQ(t.nodes[0].split, 4);
  EXPECT_THROW(kd_split(g, 0), Error);
}

// For each ray the leaves it crosses, sorted by where it enters them, must appear in the
// visibility order in that sequence.
void expect_order_matches_depth_sort(const KdTree& t, const std::vector<Ray>& rays, Vec3 eye, bool ortho, Vec3 view,
                                     const char* what) {
  const std::vector<int> order = visibility_order(t, eye, ortho, view);
  ASSERT_EQ(order.size(), t.leaves.size());
  std::vector<int> position(order.size());
  for (std::size_t i = 0; i < order.size(); ++i) position[order[i]] = int(i);
  for (const Ray& r : rays) {
    std::vector<std::pair<double, int>> hits;
    for (std::size_t i = 0; i < t.leaves.size(); ++i) {
      if (t.leaves[i].empty()) continue;
      double t0, t1;
      // A ray starting inside a leaf enters it at 0; grazes of zero length say nothing.
      if (intersect_box(r, leaf_box(t.leaves[i]), &t0, &t1) && t1 - t0 > 1e-9) hits.push_back({t0, int(i)});
    }
    std::sort(hits.begin(), hits.end());
    for (std::size_t i = 1; i < hits.size(); ++i)
      ASSERT_LT(position[hits[i - 1].second], position[hits[i].second])
          << what << ": " << t.leaves.size() << " leaves, leaves " << hits[i - 1].second << " then " << hits[i].second;
  }
}

TEST(VisibilityOrder, AgreesWithPerRayDepthSortingForOneTo1024Leaves) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  for (const Dims d : {Dims{37, 29, 23}, Dims{6, 5, 4}}) {
    const Vec3 size{double(d.x), double(d.y), double(d.z)};
    const auto inside = [&] { return Vec3{u(rng) * size.x - 0.5, u(rng) * size.y - 0.5, u(rng) * size.z - 0.5}; };
    for (int n = 1; n <= 1024; ++n) {
      const KdTree t = kd_split(uniform_cost(d), n);
      // Perspective eyes: outside, inside, and on the root's split plane.
      Vec3 on_plane = inside();
      if (t.nodes[0].axis >= 0) on_plane[t.nodes[0].axis] = double(t.nodes[0].split) - 0.5;
      const Vec3 eyes[3] = {Vec3{-40, 70, -25} + Vec3{u(rng), u(rng), u(rng)} * 10.0, inside(), on_plane};
      for (const Vec3& eye : eyes) {
        std::vector<Ray> rays;
        for (int i = 0; i < 12; ++i) rays.push_back({eye, normalize(inside() - eye)});
        expect_order_matches_depth_sort(t, rays, eye, false, {}, "perspective");
      }
      // An eye at infinity: parallel rays along a random direction.
      const Vec3 view = normalize(Vec3{u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5});
      std::vector<Ray> rays;
      for (int i = 0; i < 12; ++i) rays.push_back({inside() - view * 200.0, view});
      expect_order_matches_depth_sort(t, rays, {}, true, view, "orthographic");
    }
  }
}

TEST(SortLast, CompositingIsIndependentOfGrouping) {
  // Random premultiplied fragments blended one by one, and in a binary-swap-like grouping
  // ((0 1)(2 3))..., agree within 1e-6.
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0, 1);
  const std::size_t pixels = 257;
  for (int n : {1, 2, 3, 5, 8, 13}) {
    std::vector<std::vector<float>> frags(n, std::vector<float>(pixels * 4));
    for (auto& f : frags)
      for (std::size_t p = 0; p < pixels; ++p) {
        const float a = u(rng) < 0.2f ? 0.0f : u(rng);
        for (int c = 0; c < 3; ++c) f[4 * p + c] = a * u(rng);
        f[4 * p + 3] = a;
      }
    std::vector<const float*> ptrs;
    for (auto& f : frags) ptrs.push_back(f.data());
    std::vector<float> serial(pixels * 4);
    composite_fragments(ptrs, pixels, FragmentBlend::over, serial.data());
    std::vector<std::vector<float>> level = frags;
    while (level.size() > 1) {
      std::vector<std::vector<float>> next;
      for (std::size_t i = 0; i + 1 < level.size(); i += 2) {
        blend_behind(level[i].data(), level[i + 1].data(), pixels, FragmentBlend::over);
        next.push_back(level[i]);
      }
      if (level.size() % 2) next.push_back(level.back());
      level = next;
    }
    for (std::size_t i = 0; i < serial.size(); ++i) ASSERT_NEAR(serial[i], level[0][i], 1e-6f) << n;
  }
  // An opaque front fragment hides what is behind it; max ignores order.
  std::vector<float> front{0.2f, 0.3f, 0.4f, 1.0f}, back{0.9f, 0.1f, 0.0f, 1.0f}, out(4);
  const float* order[2] = {front.data(), back.data()};
  composite_fragments(order, 1, FragmentBlend::over, out.data());
  EXPECT_EQ(out, front);
  composite_fragments(order, 1, FragmentBlend::max, out.data());
  EXPECT_EQ(out, (std::vector<float>{0.9f, 0.3f, 0.4f, 1.0f}));
}

}  // namespace
}  // namespace dasray
