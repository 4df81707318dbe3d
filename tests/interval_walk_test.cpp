// The lattice modes' empty-space intervals (empty_space.h's visit_interval over cell_levels.h's
// bytes): each empty cell's radius is its Chebyshev distance to the nearest occupied cell, an
// empty interval never holds a point of an occupied cell, the intervals meet exactly the
// occupied cells the 8^3 walk meets, and the packet core stays bit for bit the scalar path
// (and skipping stays exact, gradient-magnitude opacity included) on a sparse volume where the
// long jumps are taken.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <set>
#include <string>

#include "dasray/macrocell_grid.h"
#include "dasray/render.h"
#include "packet_test_support.h"
#include "render/cell_levels.h"
#include "render/empty_space.h"

namespace dasray {
namespace {

// Air with a few small dense blobs: wide empty space between them, as around a head.
Volume sparse_volume(Dims dims, std::uint32_t seed) {
  Volume v(dims, ScalarType::int16, {1.0, 0.9, 1.2}, {0, 0, 0});
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  struct Blob {
    double x, y, z, r;
  };
  std::vector<Blob> blobs;
  for (int b = 0; b < 4; ++b) blobs.push_back({u(rng) * dims.x, u(rng) * dims.y, u(rng) * dims.z, 2 + u(rng) * 6});
  for (std::int64_t k = 0; k < dims.z; ++k)
    for (std::int64_t j = 0; j < dims.y; ++j)
      for (std::int64_t i = 0; i < dims.x; ++i) {
        double value = -1000;
        for (const Blob& b : blobs) {
          const double d = std::sqrt((i - b.x) * (i - b.x) + (j - b.y) * (j - b.y) + (k - b.z) * (k - b.z));
          if (d < b.r) value = std::max(value, 1500 * (1 - d / b.r) - 200);
        }
        v.set_value(i, j, k, value);
      }
  v.update_range();
  return v;
}

TransferFunction bone_tf() {
  return TransferFunction({{-1000, {0, 0, 0, 0}}, {0, {1, 0.8f, 0.6f, 0}}, {300, {1, 0.9f, 0.8f, 0.3f}},
                           {1300, {1, 1, 1, 0.9f}}});
}

struct Skipping {
  MacrocellGrid grid;
  CellOccupancy occupancy;
  std::vector<std::uint8_t> levels;
  CellSkipper skipper;
};

Skipping skipping_for(const Volume& v) {
  Skipping s;
  s.grid = MacrocellGrid(v);
  const TransferFunction tf = bone_tf();
  s.occupancy = CellOccupancy(s.grid, TfTable::build(tf, tf.value_lo(), tf.value_hi()), SkipRule{});
  s.levels = cell_levels(s.grid, s.occupancy);
  const Dims d = v.dims();
  s.skipper = {s.levels.data(), s.grid.cells_x(), s.grid.cells_y(), s.grid.cells_z(),
               float(d.x - 1), float(d.y - 1), float(d.z - 1)};
  return s;
}

TEST(CellLevels, RadiusIsTheChebyshevDistanceToTheNearestOccupiedCell) {
  const Volume v = sparse_volume({120, 104, 88}, 3);
  const Skipping s = skipping_for(v);
  const MacrocellGrid& g = s.grid;
  ASSERT_GT(s.occupancy.occupied_count(), 0u);
  int far = 0;
  for (int z = 0; z < g.cells_z(); ++z)
    for (int y = 0; y < g.cells_y(); ++y)
      for (int x = 0; x < g.cells_x(); ++x) {
        const std::uint8_t level = s.levels[g.index(x, y, z)];
        if (s.occupancy.occupied(g.index(x, y, z))) {
          EXPECT_EQ(level, kCellOccupied);
          continue;
        }
        ASSERT_EQ(level & kCellOccupied, 0);
        // The brute-force distance: the smallest max(|dx|, |dy|, |dz|) to an occupied cell.
        int nearest = 1 << 20;
        for (int c = 0; c < int(g.cell_count()); ++c) {
          if (!s.occupancy.occupied(c)) continue;
          const int cx = c % g.cells_x(), cy = (c / g.cells_x()) % g.cells_y(), cz = c / (g.cells_x() * g.cells_y());
          nearest = std::min(nearest, std::max({std::abs(cx - x), std::abs(cy - y), std::abs(cz - z)}));
        }
        EXPECT_EQ(level >> 1, std::min(nearest, kMaxEmptyRadius)) << "cell " << x << "," << y << "," << z;
        far += (level >> 1) >= 3;
      }
  EXPECT_GT(far, 50) << "the volume should have wide empty space";
}

// The ray's cell at t, and whether it is occupied.
std::size_t cell_at(const Skipping& s, const IndexRay& ray, float t) {
  const Vec3f p = ray.at(t);
  return s.grid.index(detail::cell_of(p.x, s.skipper.max_x), detail::cell_of(p.y, s.skipper.max_y),
                      detail::cell_of(p.z, s.skipper.max_z));
}

// The occupied cells a walk meets from t0 to t1, stepping past each interval's exit.
template <class Visit>
std::set<std::size_t> occupied_cells_met(const Skipping& s, const IndexRay& ray, float t0, float t1, Visit visit,
                                         int* visits, int* empty_points_in_occupied) {
  const RayInverse inverse(ray);
  std::set<std::size_t> met;
  for (float t = t0; t < t1;) {
    const CellVisit cell = visit(s.skipper, ray, inverse, t);
    ++*visits;
    const float exit = std::min(cell.t_exit, t1);
    if (!cell.empty) {
      met.insert(cell_at(s, ray, t));
    } else {
      // Every point well inside the empty interval lies in an empty cell.
      for (int i = 1; i < 64; ++i) {
        const float x = t + (exit - t) * float(i) / 64.0f;
        if (std::fabs(x - exit) < 1e-3f) continue;
        *empty_points_in_occupied += s.occupancy.occupied(cell_at(s, ray, x));
      }
    }
    t = std::max(exit, t) + 1e-3f;
  }
  return met;
}

TEST(IntervalWalk, MeetsExactlyTheOccupiedCellsOfTheCellWalkInFewerVisits) {
  const Volume v = sparse_volume({120, 104, 88}, 5);
  const Skipping s = skipping_for(v);
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(0, 1);
  const Dims d = v.dims();
  int coarse_visits = 0, fine_visits = 0, bad = 0, rays = 0;
  for (int r = 0; r < 3000; ++r) {
    // A chord of the box between two random points on (or just inside) its faces.
    const Vec3f a{u(rng) * (d.x - 1), u(rng) * (d.y - 1), u(rng) * (d.z - 1)};
    Vec3f b{u(rng) * (d.x - 1), u(rng) * (d.y - 1), u(rng) * (d.z - 1)};
    if (r % 3 == 0) b.y = a.y;  // some rays parallel to a face
    const Vec3f dir{b.x - a.x, b.y - a.y, b.z - a.z};
    const float len = std::sqrt(dir.x * dir.x + dir.y * dir.y + dir.z * dir.z);
    if (len < 1) continue;
    const IndexRay ray{a, {dir.x / len, dir.y / len, dir.z / len}};
    ++rays;
    const std::set<std::size_t> fine = occupied_cells_met(s, ray, 0, len, visit_cell, &fine_visits, &bad);
    const std::set<std::size_t> coarse = occupied_cells_met(s, ray, 0, len, visit_interval, &coarse_visits, &bad);
    EXPECT_EQ(coarse, fine) << "ray " << r;
  }
  EXPECT_EQ(bad, 0) << "points of occupied cells inside empty intervals";
  EXPECT_LT(coarse_visits, 0.7 * fine_visits) << "the empty cubes should save visits";
  std::printf("%d rays: %d interval visits, %d cell visits\n", rays, coarse_visits, fine_visits);
}

bool same_pixels(const ImageF& a, const ImageF& b) {
  return a.pixels.size() == b.pixels.size() &&
         std::memcmp(a.pixels.data(), b.pixels.data(), a.pixels.size() * sizeof(float)) == 0;
}

// The long jumps in lanes against the scalar path, and skipping against no skipping.
TEST(IntervalWalk, PacketCoreMatchesScalarAndSkippingIsExactOnASparseVolume) {
  test::Restore restore;
  const Volume v = sparse_volume({96, 88, 80}, 9);
  const TransferFunction tf = bone_tf();
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> u(0, 1);
  int compared = 0;
  for (const char* target : {"avx2", "avx512"}) {
    if (!set_packet_target(target)) {
      std::printf("%s is not available on this CPU: not compared\n", target);
      continue;
    }
    for (int view = 0; view < 12; ++view) {
      RenderParams p = test::random_small_view(rng, view);
      const RenderMode modes[] = {RenderMode::fixed, RenderMode::iso, RenderMode::das, RenderMode::das_iso};
      p.mode = modes[view % 4];
      if (p.mode == RenderMode::iso) p.isovalue = 200 + u(rng) * 600;
      const std::string what = std::string(target) + " view " + std::to_string(view) + " mode " + std::to_string(int(p.mode));
      set_packet_core(true);
      const RenderResult packet = render(v, tf, p);
      set_packet_core(false);
      const RenderResult scalar = render(v, tf, p);
      test::expect_packet_equals_scalar(packet, scalar, what);
      if (p.mode == RenderMode::fixed || p.mode == RenderMode::iso) {
        RenderParams q = p;
        q.empty_space_skipping = false;
        EXPECT_TRUE(same_pixels(render(v, tf, q).image, scalar.image)) << what << ": skipping changed the image";
      }
      compared += scalar.stats.samples > 0;
    }
  }
  std::printf("%d views compared\n", compared);
}

// Gradient-magnitude opacity marches the fixed lattice per ray with the same intervals.
TEST(IntervalWalk, GradientOpacitySkippingIsExactOnASparseVolume) {
  const Volume v = sparse_volume({96, 88, 80}, 13);
  TransferFunction tf = bone_tf();
  tf.set_gradient_opacity({{0, 0.2f}, {200, 1.0f}});
  ASSERT_TRUE(tf.has_gradient_opacity());
  for (double azimuth : {10.0, 75.0, 140.0, 230.0}) {
    RenderParams p;
    p.width = p.height = 48;
    p.camera.azimuth_deg = azimuth;
    p.camera.elevation_deg = 25;
    p.step_voxels = 0.5;
    p.jitter = true;
    p.threads = 2;
    const RenderResult skipped = render(v, tf, p);
    p.empty_space_skipping = false;
    const RenderResult all = render(v, tf, p);
    EXPECT_TRUE(same_pixels(skipped.image, all.image)) << "azimuth " << azimuth;
    EXPECT_LT(skipped.stats.samples, all.stats.samples / 2) << "skipping should save samples";
  }
}

}  // namespace
}  // namespace dasray
