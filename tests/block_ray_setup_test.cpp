// The packet core's block ray set-up (src/render/block_ray_setup.h) against the
// per-ray path's reference (Camera::ray, render.cpp's to_index, intersect_box,
// make_shading_ray), compared bit for bit in double before anything is rounded
// to float: an oblique direction matrix, anisotropic spacing, random orbit,
// zoom, pan and both projections, blocks that cross the image edge and views
// that graze or miss the box.
#include "render/block_ray_setup.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "dasray/camera.h"
#include "dasray/volume.h"
#include "render/packet/packet_batch.h"
#include "render/shading.h"

using namespace dasray;

namespace {

// render.cpp's to_index, repeated here as the reference it is.
IndexRay reference_index(const Ray &ray, const Volume &geometry, Vec3 origin_mm) {
  const Mat3 index_from_world = geometry.direction().transposed();
  const Vec3 s = geometry.spacing_mm();
  const Vec3 o = div(index_from_world * (ray.origin - origin_mm), s);
  const Vec3 d = div(index_from_world * ray.direction, s);
  return {{float(o.x), float(o.y), float(o.z)}, {float(d.x), float(d.y), float(d.z)}};
}

Mat3 rotation(double a, double b) {  // about z by a, then about x by b
  const Mat3 z = Mat3::from_columns({std::cos(a), std::sin(a), 0}, {-std::sin(a), std::cos(a), 0}, {0, 0, 1});
  const Mat3 x = Mat3::from_columns({1, 0, 0}, {0, std::cos(b), std::sin(b)}, {0, -std::sin(b), std::cos(b)});
  Mat3 r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r.m[i][j] = x.m[i][0] * z.m[0][j] + x.m[i][1] * z.m[1][j] + x.m[i][2] * z.m[2][j];
  return r;
}

// Lifts a forced dispatch target at the end of a test, however it ends.
struct AnyTarget {
  ~AnyTarget() { packet::force_target("auto"); }
};

void expect_random_views_match() {
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> u(0, 1);
  int hits = 0, misses = 0;
  for (int view = 0; view < 60; ++view) {
    Volume geometry({20 + int(u(rng) * 40), 20 + int(u(rng) * 40), 10 + int(u(rng) * 30)}, ScalarType::int16,
                    {0.4 + u(rng), 0.4 + u(rng), 0.5 + 2 * u(rng)}, {u(rng) * 50 - 25, u(rng) * 50 - 25, u(rng) * 20});
    if (view % 3 != 0) geometry.set_direction(rotation(u(rng) * 6.28, u(rng) - 0.5));
    CameraParams c;
    c.azimuth_deg = u(rng) * 360, c.elevation_deg = u(rng) * 160 - 80;
    c.zoom = 0.5 + 3 * u(rng), c.orthographic = view % 2 == 0;
    c.pan_x = u(rng) - 0.5, c.pan_y = u(rng) - 0.5;
    const int width = 17 + int(u(rng) * 30), height = 13 + int(u(rng) * 30);
    const Camera camera = Camera::fit(c, geometry, width, height);
    const Vec3 origin_mm = geometry.origin_mm();
    const Box box = index_box(geometry);
    const Mat3 gradient = rotation(u(rng), u(rng));
    RayContext ctx;
    ctx.world_from_index_gradient = gradient;
    const BlockRaySetup setup(camera, geometry, origin_mm, box, gradient);
    BlockRays rays;
    for (int by = 0; by < height; by += 4)
      for (int bx = 0; bx < width; bx += 4) {
        setup.setup(bx, by, &rays);
        for (int k = 0; k < kSetupBlock; ++k) {
          const int px = bx + k % 4, py = by + k / 4;
          if (px >= width || py >= height) continue;
          const Ray world = camera.ray(px, py);
          const Ray block_world = rays.world_ray(k);
          for (int a = 0; a < 3; ++a) {
            ASSERT_EQ(block_world.origin[a], world.origin[a]) << px << ", " << py;
            ASSERT_EQ(block_world.direction[a], world.direction[a]) << px << ", " << py;
          }
          const IndexRay index = reference_index(world, geometry, origin_mm);
          const IndexRay block_index = rays.index_ray(k);
          ASSERT_EQ(block_index.origin.x, index.origin.x);
          ASSERT_EQ(block_index.origin.y, index.origin.y);
          ASSERT_EQ(block_index.origin.z, index.origin.z);
          ASSERT_EQ(block_index.direction.x, index.direction.x);
          ASSERT_EQ(block_index.direction.y, index.direction.y);
          ASSERT_EQ(block_index.direction.z, index.direction.z);
          double t0 = 0, t1 = 0;
          // The reference slab test reads the block's floats (equal to the reference's, as just
          // asserted), as render.cpp's per-ray path reads its own.
          const Ray index_ray{{rays.ox[k], rays.oy[k], rays.oz[k]}, {rays.dx[k], rays.dy[k], rays.dz[k]}};
          const bool hit = intersect_box(index_ray, box, &t0, &t1);
          ASSERT_EQ(rays.hit[k], hit) << px << ", " << py;
          if (hit) {
            ASSERT_EQ(rays.t_enter[k], t0) << px << ", " << py;
            ASSERT_EQ(rays.t_exit[k], t1);
            ++hits;
          } else {
            ++misses;
          }
          const ShadingRay shading = make_shading_ray(ctx, world.direction);
          ASSERT_EQ(rays.vx[k], shading.view_index.x);
          ASSERT_EQ(rays.vy[k], shading.view_index.y);
          ASSERT_EQ(rays.vz[k], shading.view_index.z);
        }
      }
  }
  EXPECT_GT(hits, 1000);
  EXPECT_GT(misses, 100);  // the views' edges miss the box
}

}  // namespace

TEST(BlockRaySetup, MatchesThePerRaySetUpBitForBit) { expect_random_views_match(); }

// setup() runs the loops compiled for the best target: each one the CPU has must give the same
// doubles (no contraction, no reassociation in any of them).
TEST(BlockRaySetup, EveryDispatchTargetMatches) {
  const AnyTarget restore;
  int targets = 0;
  for (const char* target : {"avx2", "avx512"}) {
    if (!packet::force_target(target)) continue;  // not on this CPU
    SCOPED_TRACE(target);
    ++targets;
    expect_random_views_match();
    if (HasFatalFailure()) return;
  }
  if (targets == 0) GTEST_SKIP() << "no AVX2 or AVX-512 on this CPU: only the baseline target runs";
}

// Axis-aligned rays: a zero direction component takes intersect_box's
// parallel-slab branch.
TEST(BlockRaySetup, ParallelSlabsMatch) {
  Volume geometry({16, 16, 16}, ScalarType::int16);
  CameraParams c;
  c.orthographic = true;  // along +y with identity directions: x and z components are zero
  const Camera camera = Camera::fit(c, geometry, 24, 24);
  const Box box = index_box(geometry);
  const BlockRaySetup setup(camera, geometry, geometry.origin_mm(), box, Mat3::identity());
  BlockRays rays;
  int hits = 0, misses = 0;
  for (int by = 0; by < 24; by += 4)
    for (int bx = 0; bx < 24; bx += 4) {
      setup.setup(bx, by, &rays);
      for (int k = 0; k < kSetupBlock; ++k) {
        const IndexRay index = rays.index_ray(k);
        ASSERT_EQ(index.direction.x, 0.0f);
        ASSERT_EQ(index.direction.z, 0.0f);
        double t0 = 0, t1 = 0;
        const Ray index_ray{{index.origin.x, index.origin.y, index.origin.z},
                            {index.direction.x, index.direction.y, index.direction.z}};
        const bool hit = intersect_box(index_ray, box, &t0, &t1);
        ASSERT_EQ(rays.hit[k], hit);
        if (hit) {
          ASSERT_EQ(rays.t_enter[k], t0);
          ASSERT_EQ(rays.t_exit[k], t1);
          ++hits;
        } else {
          ++misses;
        }
      }
    }
  EXPECT_GT(hits, 100);
  EXPECT_GT(misses, 50);
}
