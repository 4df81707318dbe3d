// The lattice modes' finer level (octant_ranges.h, cell_levels.h occupied_octants,
// empty_space.h visit_crossing): each 4^3 octant's range covers its voxels with the one-voxel
// margin, an octant whose range excludes the isovalue (iso) or classifies transparent (fixed)
// is left at once, a crossing in a thin feature is still found, and iso and fixed with
// skipping stay bit-identical to their renders without (per-ray path and packet core) on
// random views.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>

#include "dasray/macrocell_grid.h"
#include "dasray/octant_ranges.h"
#include "dasray/render.h"
#include "packet_test_support.h"
#include "render/cell_levels.h"
#include "render/empty_space.h"

namespace dasray {
namespace {

Volume noisy(Dims dims, std::uint32_t seed) {
  Volume v(dims, ScalarType::int16, {1.0, 1.0, 1.0}, {0, 0, 0});
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> u(-500, 1500);
  for (std::int64_t k = 0; k < dims.z; ++k)
    for (std::int64_t j = 0; j < dims.y; ++j)
      for (std::int64_t i = 0; i < dims.x; ++i) v.set_value(i, j, k, u(rng));
  v.update_range();
  return v;
}

// Air (0) with one-voxel plates of 1000 and a small dense blob: surfaces that fill only a few
// octants of the cells they cross.
Volume plates(Dims dims) {
  Volume v(dims, ScalarType::int16, {1.0, 1.1, 0.9}, {0, 0, 0});
  for (std::int64_t k = 0; k < dims.z; ++k)
    for (std::int64_t j = 0; j < dims.y; ++j)
      for (std::int64_t i = 0; i < dims.x; ++i) {
        const double d = std::hypot(i - 30.0, j - 22.0, k - 17.0);
        const bool plate = (i == 12 && j > 4 && j < 30) || (k == 20 && i > 24 && i < 40) || (j == 35 && k < 12);
        v.set_value(i, j, k, plate ? 1000 : (d < 3.5 ? 1000 * (1 - d / 3.5) : 0));
      }
  v.update_range();
  return v;
}

bool same_pixels(const ImageF& a, const ImageF& b) {
  return a.pixels.size() == b.pixels.size() &&
         std::memcmp(a.pixels.data(), b.pixels.data(), a.pixels.size() * sizeof(float)) == 0;
}

// Renders p without skipping (per ray), then with it per ray and in lanes, and expects all
// three to agree bit for bit; adds the samples with and without skipping to *skipped and
// *taken. Returns the unskipped render.
RenderResult expect_skipping_exact(const Volume& v, const TransferFunction& tf, const RenderParams& p,
                                   const std::string& what, std::int64_t* skipped, std::int64_t* taken) {
  RenderParams all = p;
  all.empty_space_skipping = false;
  set_packet_core(false);
  RenderResult reference = render(v, tf, all);
  const RenderResult scalar = render(v, tf, p);
  set_packet_core(true);
  const RenderResult packet = render(v, tf, p);
  EXPECT_TRUE(same_pixels(scalar.image, reference.image)) << what << ": skipping changed the per-ray image";
  test::expect_packet_equals_scalar(packet, scalar, what);
  EXPECT_LE(scalar.stats.samples, reference.stats.samples) << what;
  *skipped += scalar.stats.samples;
  *taken += reference.stats.samples;
  return reference;
}

TEST(OctantRanges, CoverEachOctantWithAOneVoxelMargin) {
  const Volume v = noisy({21, 13, 10}, 5);  // partial last cells on every axis
  const MacrocellGrid grid(v);
  const OctantRanges octants(v);
  ASSERT_EQ(octants.cell_count(), grid.cell_count());
  const Dims d = v.dims();
  int empty = 0;
  for (int cz = 0; cz < grid.cells_z(); ++cz)
    for (int cy = 0; cy < grid.cells_y(); ++cy)
      for (int cx = 0; cx < grid.cells_x(); ++cx)
        for (int o = 0; o < 8; ++o) {
          // The brute force: voxels 8c + 4h - 1 .. 8c + 4h + 5 on each axis, clamped to the grid.
          const int c[3] = {cx, cy, cz}, n[3] = {int(d.x), int(d.y), int(d.z)};
          int lo[3], hi[3];
          for (int a = 0; a < 3; ++a) {
            const int h = (o >> a) & 1;
            lo[a] = std::max(8 * c[a] + 4 * h - 1, 0);
            hi[a] = std::min(8 * c[a] + 4 * h + 5, n[a] - 1);
          }
          float vlo = INFINITY, vhi = -INFINITY;
          for (int k = lo[2]; k <= hi[2]; ++k)
            for (int j = lo[1]; j <= hi[1]; ++j)
              for (int i = lo[0]; i <= hi[0]; ++i) {
                vlo = std::min(vlo, float(v.value_at(i, j, k)));
                vhi = std::max(vhi, float(v.value_at(i, j, k)));
              }
          const MacrocellGrid::Range r = octants.range(grid.index(cx, cy, cz), o);
          EXPECT_EQ(r.lo, vlo) << "cell " << cx << "," << cy << "," << cz << " octant " << o;
          EXPECT_EQ(r.hi, vhi) << "cell " << cx << "," << cy << "," << cz << " octant " << o;
          empty += vlo > vhi;
        }
  EXPECT_GT(empty, 0) << "octants past the last voxel should hold nothing";
}

// One bright voxel at (6, 6, 6) in air: only octant 7 (positions 4..8 on each axis) of cell 0
// may hold the isovalue; a ray in octant 0 leaves it at its face x = 4, one in octant 7 samples.
TEST(CrossingOctants, AnOctantWhoseRangeExcludesTheIsovalueIsSkipped) {
  Volume v({16, 16, 16}, ScalarType::int16, {1, 1, 1}, {0, 0, 0});
  v.set_value(6, 6, 6, 100);
  v.update_range();
  const MacrocellGrid grid(v);
  const TransferFunction tf({{0, {0, 0, 0, 0}}, {100, {1, 1, 1, 1}}});
  const CellOccupancy occupancy(grid, TfTable::build(tf, 0, 100), SkipRule{false, true, 50});
  ASSERT_TRUE(occupancy.occupied(grid.index(0, 0, 0)));
  const std::vector<std::uint8_t> levels = cell_levels(grid, occupancy);
  const std::vector<std::uint8_t> bits = occupied_octants(OctantRanges(v), occupancy, TfTable::build(tf, 0, 100), SkipRule{false, true, 50});
  EXPECT_EQ(bits[grid.index(0, 0, 0)], 0x80);
  EXPECT_EQ(bits[grid.index(1, 1, 1)], 0) << "an empty cell has no octant bits";
  CellSkipper s{levels.data(), grid.cells_x(), grid.cells_y(), grid.cells_z(), 15, 15, 15};
  s.octants = bits.data();
  const IndexRay ray{{0.5f, 1.5f, 1.5f}, {1, 0, 0}};
  const RayInverse inverse(ray);
  const CellVisit in_octant0 = visit_crossing(s, ray, inverse, 0.0f);
  EXPECT_TRUE(in_octant0.empty);
  EXPECT_FLOAT_EQ(in_octant0.t_exit, 3.5f);  // x = 4
  const IndexRay through{{0.5f, 5.5f, 5.5f}, {1, 0, 0}};
  const RayInverse through_inverse(through);
  EXPECT_TRUE(visit_crossing(s, through, through_inverse, 0.0f).empty);  // octant 6: x < 4
  const CellVisit in_octant7 = visit_crossing(s, through, through_inverse, 4.0f);
  EXPECT_FALSE(in_octant7.empty);
  EXPECT_FLOAT_EQ(in_octant7.t_exit, 7.5f);  // x = 8
  s.octants = nullptr;  // without octants: the whole occupied cell
  EXPECT_FALSE(visit_crossing(s, ray, inverse, 0.0f).empty);
}

// Thin plates and a small blob, every view through them: the plates' one-voxel crossings are
// found (the surface covers pixels) and skipping changes no pixel, per ray and in lanes.
TEST(CrossingOctants, IsoSkippingIsExactAndFindsThinFeaturesOnRandomViews) {
  test::Restore restore;
  const Volume v = plates({44, 40, 30});
  const TransferFunction tf({{0, {0, 0, 0, 0}}, {1000, {1, 1, 1, 1}}});
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> u(0, 1);
  std::int64_t skipped = 0, taken = 0;
  for (int view = 0; view < 16; ++view) {
    RenderParams p = test::random_small_view(rng, view);
    p.mode = RenderMode::iso;
    p.isovalue = 50 + u(rng) * 900;
    const std::string what = "view " + std::to_string(view);
    const RenderResult reference = expect_skipping_exact(v, tf, p, what, &skipped, &taken);
    int hits = 0;
    for (std::size_t i = 3; i < reference.image.pixels.size(); i += 4) hits += reference.image.pixels[i] == 1.0f;
    EXPECT_GT(hits, 20) << what << ": the plates should cover pixels";
  }
  EXPECT_LT(skipped, taken * 6 / 10) << "skipping should save samples";
  std::printf("iso samples with skipping: %.1f %% of those without\n", 100.0 * double(skipped) / double(taken));
}

// The fixed mode's rule: an octant is occupied where some value of its range is opaque. With
// the bright voxel opaque and air transparent only octant 7 is; with air opaque every octant is.
TEST(OccupiedOctants, FixedModeKeepsTheOctantsWhoseRangeIsOpaque) {
  Volume v({16, 16, 16}, ScalarType::int16, {1, 1, 1}, {0, 0, 0});
  v.set_value(6, 6, 6, 100);
  v.update_range();
  const MacrocellGrid grid(v);
  const SkipRule fixed{true, false, 0};
  const TfTable bright = TfTable::build(TransferFunction({{0, {0, 0, 0, 0}}, {40, {0, 0, 0, 0}}, {100, {1, 1, 1, 1}}}), 0, 100);
  const CellOccupancy occupancy(grid, bright, fixed);
  ASSERT_TRUE(occupancy.occupied(grid.index(0, 0, 0)));
  EXPECT_FALSE(occupancy.occupied(grid.index(1, 1, 1)));
  const std::vector<std::uint8_t> bits = occupied_octants(OctantRanges(v), occupancy, bright, fixed);
  EXPECT_EQ(bits[grid.index(0, 0, 0)], 0x80);
  EXPECT_EQ(bits[grid.index(1, 1, 1)], 0);
  const TfTable fog = TfTable::build(TransferFunction({{0, {1, 1, 1, 0.1f}}, {100, {1, 1, 1, 1}}}), 0, 100);
  const CellOccupancy everywhere(grid, fog, fixed);
  EXPECT_EQ(occupied_octants(OctantRanges(v), everywhere, fog, fixed)[grid.index(1, 1, 1)], 0xff);
}

// Thin plates and a small blob under a TF whose ramp starts well above air: fixed-step
// composite with skipping changes no pixel, per ray and in lanes, on random views and steps.
TEST(OccupiedOctants, FixedSkippingIsExactOnRandomViews) {
  test::Restore restore;
  const Volume v = plates({44, 40, 30});
  std::mt19937 rng(47);
  std::uniform_real_distribution<double> u(0, 1);
  std::int64_t skipped = 0, taken = 0;
  for (int view = 0; view < 12; ++view) {
    const float ramp = float(100 + u(rng) * 600);
    const TransferFunction tf({{0, {0, 0, 0, 0}}, {ramp, {0.9f, 0.6f, 0.3f, 0}}, {1000, {1, 1, 1, 0.8f}}});
    RenderParams p = test::random_small_view(rng, view);
    p.mode = RenderMode::fixed;
    const std::string what = "view " + std::to_string(view);
    const RenderResult reference = expect_skipping_exact(v, tf, p, what, &skipped, &taken);
    float alpha = 0;
    for (std::size_t i = 3; i < reference.image.pixels.size(); i += 4) alpha += reference.image.pixels[i];
    EXPECT_GT(alpha, 5.0f) << what << ": the plates should show";
  }
  EXPECT_LT(skipped, taken * 44 / 100) << "the octants should save samples (47 % with the 8^3 cells alone)";
  std::printf("fixed samples with skipping: %.1f %% of those without\n", 100.0 * double(skipped) / double(taken));
}

}  // namespace
}  // namespace dasray
