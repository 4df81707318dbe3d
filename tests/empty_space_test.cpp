// Empty-space skipping: the macrocell ranges, the per-TF occupancy, and the promise that
// skipping is exact for the fixed and iso modes (same image, fewer samples) and never skips
// a crossing in DAS.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "dasray/camera.h"
#include "dasray/error.h"
#include "dasray/macrocell_grid.h"
#include "dasray/phantom.h"
#include "dasray/render.h"
#include "render_test_support.h"

using namespace dasray;

namespace {

// Opaque from `edge` up, transparent below.
TransferFunction step_tf(double edge) {
  return TransferFunction({{edge - 1, {1, 1, 1, 0}}, {edge, {1, 0.8f, 0.6f, 0.3f}}, {edge + 1000, {1, 1, 1, 0.3f}}});
}

bool same_pixels(const ImageF& a, const ImageF& b) {
  return a.pixels.size() == b.pixels.size() &&
         std::memcmp(a.pixels.data(), b.pixels.data(), a.pixels.size() * sizeof(float)) == 0;
}

}  // namespace

TEST(MacrocellGrid, RangesCoverEachCellWithAOneVoxelMargin) {
  // value = i along x: cell c must hold [8c - 1, 8c + 9] clamped to [0, 19].
  const Volume v = make_ramp({20, 3, 3}, 0.0, {1, 0, 0});
  const MacrocellGrid grid(v);
  ASSERT_EQ(grid.cells_x(), 3);  // positions clamp to [0, 19]: cells [0,8), [8,16), [16,19]
  EXPECT_EQ(grid.cells_y(), 1);
  EXPECT_FLOAT_EQ(grid.range(0, 0, 0).lo, 0);
  EXPECT_FLOAT_EQ(grid.range(0, 0, 0).hi, 9);
  EXPECT_FLOAT_EQ(grid.range(1, 0, 0).lo, 7);
  EXPECT_FLOAT_EQ(grid.range(1, 0, 0).hi, 17);
  EXPECT_FLOAT_EQ(grid.range(2, 0, 0).lo, 15);
  EXPECT_FLOAT_EQ(grid.range(2, 0, 0).hi, 19);
}

TEST(MacrocellGrid, NanVoxelMakesItsCellsAlwaysOccupied) {
  Volume v = make_constant({16, 16, 16}, 0.0);
  v.data<float>()[5 + 16 * (5 + 16 * 5)] = NAN;
  const MacrocellGrid grid(v);
  const TfTable table = TfTable::build(step_tf(100), 0, 1);
  const CellOccupancy occupancy(grid, table, SkipRule{true, false, 0});
  EXPECT_TRUE(occupancy.occupied(grid.index(0, 0, 0)));
  EXPECT_FALSE(occupancy.occupied(grid.index(1, 1, 1)));
}

TEST(CellOccupancy, FollowsTheTransferFunctionAndTheIsovalue) {
  const Volume v = make_ramp({64, 4, 4}, 0.0, {1, 0, 0});  // cells of x: 0..7 hold values -1..72
  const MacrocellGrid grid(v);
  const TfTable table = TfTable::build(step_tf(40), 0, 63);
  const CellOccupancy by_opacity(grid, table, SkipRule{true, false, 0});
  // Cells whose ranges stay below 39 (the TF's last transparent value) are empty.
  for (int cx = 0; cx < grid.cells_x(); ++cx)
    EXPECT_EQ(by_opacity.occupied(grid.index(cx, 0, 0)), grid.range(cx, 0, 0).hi >= 39.0f) << "cell " << cx;
  const CellOccupancy by_crossing(grid, table, SkipRule{false, true, 20.5f});
  for (int cx = 0; cx < grid.cells_x(); ++cx) {
    const auto r = grid.range(cx, 0, 0);
    EXPECT_EQ(by_crossing.occupied(grid.index(cx, 0, 0)), r.lo <= 20.5f && 20.5f <= r.hi) << "cell " << cx;
  }
}

// Skipping only drops samples that classify as transparent (or, for iso, that cannot bracket
// a crossing), so the image must be bit-identical while far fewer samples are taken.
TEST(EmptySpaceSkipping, FixedAndIsoImagesAreBitIdentical) {
  const Volume v = make_shepp_logan(96);
  int views = 0;
  for (RenderMode mode : {RenderMode::fixed, RenderMode::iso}) {
    for (double azimuth : {0.0, 37.0, 90.0, 211.0}) {
      for (double elevation : {0.0, 28.0, -61.0}) {
        RenderParams p;
        p.mode = mode;
        p.width = p.height = 96;
        p.camera.azimuth_deg = azimuth;
        p.camera.elevation_deg = elevation;
        p.isovalue = 20;  // HU of the brain ellipsoids' rim in this phantom
        p.empty_space_skipping = false;
        const TransferFunction tf = step_tf(15);
        const RenderResult all = render(v, tf, p);
        p.empty_space_skipping = true;
        const RenderResult skipped = render(v, tf, p);
        EXPECT_TRUE(same_pixels(all.image, skipped.image)) << "mode " << int(mode) << " az " << azimuth << " el " << elevation;
        EXPECT_LT(skipped.stats.samples, all.stats.samples * 0.8) << "skipping should save samples";
        ++views;
      }
    }
  }
  EXPECT_EQ(views, 24);
}

// A one-voxel plate exactly on a macrocell face, seen edge-on-ish: the riskiest place for a
// skip to step over material. The image must still match the unskipped render.
TEST(EmptySpaceSkipping, ThinPlateOnACellFaceIsNeverSkipped) {
  const Volume v = make_box({40, 40, 40}, {16, 4, 4}, {16, 35, 35});
  for (double azimuth : {0.0, 45.0, 89.0, 91.0, 135.0}) {
    RenderParams p;
    p.width = p.height = 64;
    p.camera.azimuth_deg = azimuth;
    p.camera.elevation_deg = 10;
    p.step_voxels = 0.7;
    const TransferFunction tf({{0.2, {1, 1, 1, 0}}, {0.3, {1, 1, 1, 0.9f}}, {1, {1, 1, 1, 0.9f}}});
    p.empty_space_skipping = false;
    const RenderResult all = render(v, tf, p);
    p.empty_space_skipping = true;
    const RenderResult skipped = render(v, tf, p);
    EXPECT_TRUE(same_pixels(all.image, skipped.image)) << "az " << azimuth;
  }
}

// Safe DAS lengthens steps only through cells that hold no crossing, so first hits on a
// sphere stay where the analytic sphere is.
TEST(EmptySpaceSkipping, SafeDasFindsTheSphereSurface) {
  const int n = 72;
  const double radius = 30;
  const Volume v = make_sphere_distance(n, radius);
  RenderParams p;
  p.width = p.height = 128;
  p.camera.orthographic = true;
  p.mode = RenderMode::das_iso;
  p.isovalue = 0.0;
  p.das.d2 = 8;  // long steps: only the cell bound keeps them honest in empty space
  const TransferFunction tf({{-1, {1, 1, 1, 1}}, {1, {1, 1, 1, 1}}});
  const RenderResult r = render(v, tf, p);
  const test::DepthError e = test::centred_sphere_depth_error(r, p, v, radius);
  EXPECT_GT(e.checked, 1000);
  EXPECT_LT(e.worst, 0.05) << "worst depth error in voxels";
}

TEST(EmptySpaceSkipping, SafeDasKeepsTheQualityOfThePapersRule) {
  const Volume v = make_shepp_logan(96);
  const TransferFunction tf = make_preset("ct-soft", v);
  RenderParams p;
  p.width = p.height = 96;
  RenderParams ref = p;
  ref.step_voxels = 0.1;
  ref.early_termination = false;
  const RenderResult reference = render(v, tf, ref);
  p.mode = RenderMode::das;
  p.empty_space_skipping = false;
  const RenderResult paper = render(v, tf, p);
  p.empty_space_skipping = true;
  const RenderResult safe = render(v, tf, p);
  const double psnr_paper = test::psnr_rgb8(reference.image, paper.image);
  const double psnr_safe = test::psnr_rgb8(reference.image, safe.image);
  EXPECT_GT(psnr_safe, psnr_paper - 0.5) << "paper " << psnr_paper << " dB, safe " << psnr_safe << " dB";
  EXPECT_LT(safe.stats.samples, paper.stats.samples);
}

