// Slices (MPR): aligned planes return the voxel planes exactly, the radiological orientation
// holds whatever the voxel order, slabs project the planes they cover.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "dasray/image.h"
#include "dasray/reslice.h"
#include "test_support.h"

namespace dasray {
namespace {

// Every voxel distinct: v = i + 32 j + 1000 k.
Volume ramp_volume(Vec3 spacing = {1, 1, 1}) {
  Volume v({20, 24, 16}, ScalarType::int16, spacing, {-10, -12, -8});
  for (int k = 0; k < 16; ++k)
    for (int j = 0; j < 24; ++j)
      for (int i = 0; i < 20; ++i) v.set_value(i, j, k, i + 32 * j + 1000 * k);
  v.update_range();
  return v;
}

SliceImage slice_at_index(const Volume& v, SliceOrientation o, std::int64_t index, ResliceParams p = {}) {
  const SlicePlane probe = make_plane(o, 0);
  return reslice(v, make_plane(o, plane_position_of_index(v, probe, index)), p);
}

TEST(Reslice, AxialAtIndexIsTheVoxelPlaneExactly) {
  const Volume v = ramp_volume();
  for (int k : {0, 7, 15}) {
    const SliceImage s = slice_at_index(v, SliceOrientation::axial, k);
    ASSERT_EQ(s.width, 20);
    ASSERT_EQ(s.height, 24);
    EXPECT_DOUBLE_EQ(s.pixel_mm, 1.0);
    for (int r = 0; r < s.height; ++r)
      for (int c = 0; c < s.width; ++c) ASSERT_EQ(s.at(c, r), v.value_at(c, r, k)) << c << "," << r << "," << k;
    // After window/level: the same grey as windowing the voxel plane by hand.
    const Image8 g = window_level(s, 9000, 7000);
    for (int r = 0; r < s.height; ++r)
      for (int c = 0; c < s.width; ++c) {
        const double x = std::clamp((v.value_at(c, r, k) - 2500) / 9000.0, 0.0, 1.0);
        ASSERT_EQ(g.at(c, r, 0), std::lround(x * 255));
      }
  }
}

TEST(Reslice, CoronalAndSagittalAreTheirVoxelPlanes) {
  const Volume v = ramp_volume();
  const SliceImage cor = slice_at_index(v, SliceOrientation::coronal, 5);
  ASSERT_EQ(cor.width, 20);
  ASSERT_EQ(cor.height, 16);
  for (int r = 0; r < cor.height; ++r)  // image down = inferior: row 0 is the top slice
    for (int c = 0; c < cor.width; ++c) ASSERT_EQ(cor.at(c, r), v.value_at(c, 5, 15 - r));
  const SliceImage sag = slice_at_index(v, SliceOrientation::sagittal, 13);
  ASSERT_EQ(sag.width, 24);
  ASSERT_EQ(sag.height, 16);
  for (int r = 0; r < sag.height; ++r)  // image right = posterior (+j), down = inferior
    for (int c = 0; c < sag.width; ++c) ASSERT_EQ(sag.at(c, r), v.value_at(13, c, 15 - r));
}

TEST(Reslice, AnisotropicSpacingGivesSquarePixelsAtTheInPlaneSpacing) {
  const Volume v = ramp_volume({1, 1, 2});
  const SliceImage cor = slice_at_index(v, SliceOrientation::coronal, 3);
  EXPECT_DOUBLE_EQ(cor.pixel_mm, 1.0);
  ASSERT_EQ(cor.width, 20);
  // 16 slices of 2 mm: the box is 32 mm high, and the 1 mm rows are anchored to the slice
  // centres, so 33 rows from edge to edge: row r sits at slice k = 15.5 - r/2 (odd rows on a
  // slice centre, even rows halfway between two, the first and last on the box's faces).
  ASSERT_EQ(cor.height, 33);
  for (int r = 0; r < cor.height; ++r) {
    const double k = std::clamp(15.5 - r / 2.0, 0.0, 15.0);
    const int k0 = std::min(int(k), 14);
    const double want = v.value_at(4, 3, k0) + (v.value_at(4, 3, k0 + 1) - v.value_at(4, 3, k0)) * (k - k0);
    ASSERT_NEAR(cor.at(4, r), want, 1e-3) << r;
  }
}

// A bright marker on the patient's left (+L), anterior (-P) and superior (+S) of centre.
Volume marker_volume(const Mat3& direction, Vec3 origin) {
  Volume v({32, 32, 32}, ScalarType::int16, {1, 1, 1}, origin);
  v.set_direction(direction);
  for (int k = 0; k < 32; ++k)
    for (int j = 0; j < 32; ++j)
      for (int i = 0; i < 32; ++i) {
        const Vec3 w = origin + direction * Vec3{double(i), double(j), double(k)};
        const bool marker = std::fabs(w.x - 10) < 3 && std::fabs(w.y + 6) < 3 && std::fabs(w.z - 8) < 3;
        v.set_value(i, j, k, marker ? 1000 : 0);
      }
  v.update_range();
  return v;
}

// Centroid (column, row) of the bright pixels.
std::pair<double, double> centroid(const SliceImage& s) {
  double sc = 0, sr = 0, n = 0;
  for (int r = 0; r < s.height; ++r)
    for (int c = 0; c < s.width; ++c)
      if (s.at(c, r) > 500) sc += c, sr += r, n += 1;
  EXPECT_GT(n, 0);
  return {sc / n, sr / n};
}

TEST(Reslice, OrientationIsRadiologicalWhateverTheVoxelOrder) {
  // LPS-stored and RAS-stored (x and y flipped) copies of the same patient.
  const Mat3 ras = Mat3::from_columns({-1, 0, 0}, {0, -1, 0}, {0, 0, 1});
  for (const auto& [direction, origin] : {std::pair{Mat3::identity(), Vec3{-15.5, -15.5, -15.5}},
                                          std::pair{ras, Vec3{15.5, 15.5, -15.5}}}) {
    const Volume v = marker_volume(direction, origin);
    ResliceParams p;
    const auto [ac, ar] = centroid(reslice(v, make_plane(SliceOrientation::axial, 8), p));
    EXPECT_GT(ac, 16) << "axial: the patient's left must be on the image right";
    EXPECT_LT(ar, 16) << "axial: anterior must be at the top";
    const auto [cc, cr] = centroid(reslice(v, make_plane(SliceOrientation::coronal, -6), p));
    EXPECT_GT(cc, 16) << "coronal: the patient's left must be on the image right";
    EXPECT_LT(cr, 16) << "coronal: superior must be at the top";
    const auto [sc, sr] = centroid(reslice(v, make_plane(SliceOrientation::sagittal, 10), p));
    EXPECT_LT(sc, 16) << "sagittal: anterior must be on the image left";
    EXPECT_LT(sr, 16) << "sagittal: superior must be at the top";
    // Exact place: column 0 sits at world x = -15.5 and row 0 at y = -15.5.
    EXPECT_NEAR(ac, 10 + 15.5, 0.01);
    EXPECT_NEAR(ar, -6 + 15.5, 0.01);
  }
}

TEST(Reslice, SlabMipMinipMeanProjectThePlanesTheyCover) {
  for (const double sz : {1.0, 2.0}) {
    const Volume v = ramp_volume({1, 1, sz});
    ResliceParams p;
    p.slab_mm = 10;
    const int half = static_cast<int>(5 / sz);  // planes within +-5 mm of the centre plane
    const int k = 7;
    for (SlabMode mode : {SlabMode::mip, SlabMode::minip, SlabMode::mean}) {
      p.slab_mode = mode;
      const SliceImage s = slice_at_index(v, SliceOrientation::axial, k, p);
      EXPECT_EQ(s.slab_planes, 2 * half + 1);
      for (int r = 0; r < s.height; r += 5)
        for (int c = 0; c < s.width; c += 3) {
          double lo = INFINITY, hi = -INFINITY, sum = 0;
          for (int kk = k - half; kk <= k + half; ++kk) {
            const double x = v.value_at(c, r, kk);
            lo = std::min(lo, x), hi = std::max(hi, x), sum += x;
          }
          const double want = mode == SlabMode::mip ? hi : mode == SlabMode::minip ? lo : sum / (2 * half + 1);
          ASSERT_NEAR(s.at(c, r), want, 1e-3) << "spacing " << sz;
        }
    }
  }
}

TEST(Reslice, SlabSkipsSamplesOutsideTheVolume) {
  const Volume v = ramp_volume();
  ResliceParams p;
  p.slab_mm = 10;
  p.slab_mode = SlabMode::mean;
  const SliceImage s = slice_at_index(v, SliceOrientation::axial, 1, p);  // planes -4..6, of which 0..6 exist
  double sum = 0;
  for (int kk = 0; kk <= 6; ++kk) sum += v.value_at(3, 4, kk);
  EXPECT_NEAR(s.at(3, 4), sum / 7, 1e-3);
}

TEST(Reslice, ObliqueAlongAnAxisIsTheStandardPlaneAndTiltedPlanesCoverTheVolume) {
  const Volume v = ramp_volume();
  const SliceImage axial = reslice(v, make_plane(SliceOrientation::axial, 0.0));
  const SliceImage oblique = reslice(v, make_plane(SliceOrientation::oblique, 0.0, {0, 0, -3}));
  ASSERT_EQ(oblique.width, axial.width);
  ASSERT_EQ(oblique.height, axial.height);
  EXPECT_EQ(oblique.values, axial.values);
  const SlicePlane tilted = make_plane(SliceOrientation::oblique, 0.0, {0, 1, 1});
  EXPECT_NEAR(dot(tilted.normal(), normalize(Vec3{0, 1, 1})), 1.0, 1e-12);
  EXPECT_NEAR(dot(tilted.right, tilted.down), 0.0, 1e-12);
  EXPECT_GT(tilted.right.x, 0.99);  // still the patient's left on the image right
  const SliceImage t = reslice(v, tilted);
  std::int64_t inside = 0;
  for (float x : t.values) inside += !std::isnan(x);
  EXPECT_GT(inside, 20 * 16);
}

// Planes on voxel centres are read straight from the voxels (reslice.cpp's voxel lattice); a
// float volume with a NaN voxel takes the sampling path. Both must give the same values.
TEST(Reslice, VoxelLatticeEqualsSampling) {
  // Equal spacings: every standard plane's pixels land on voxel centres.
  const Volume ints = ramp_volume({1.5, 1.5, 1.5});
  Volume floats({20, 24, 16}, ScalarType::float32, {1.5, 1.5, 1.5}, {-10, -12, -8});
  for (int k = 0; k < 16; ++k)
    for (int j = 0; j < 24; ++j)
      for (int i = 0; i < 20; ++i) floats.set_value(i, j, k, ints.value_at(i, j, k));
  floats.update_range();
  // Voxel (0, 0, 0), far from the planes compared, set after the range (which refuses NaN).
  const_cast<float*>(floats.data<float>())[0] = NAN;
  for (const SliceOrientation o : {SliceOrientation::axial, SliceOrientation::coronal, SliceOrientation::sagittal})
    for (const double slab : {0.0, 5.0}) {
      ResliceParams p;
      p.slab_mm = slab;
      p.slab_mode = SlabMode::mean;
      const SliceImage a = slice_at_index(ints, o, 8, p), b = slice_at_index(floats, o, 8, p);
      ASSERT_EQ(a.width, b.width);
      ASSERT_EQ(a.height, b.height);
      for (std::size_t i = 0; i < a.values.size(); ++i)
        ASSERT_EQ(a.values[i], b.values[i]) << "plane " << int(o) << " slab " << slab << " pixel " << i;
    }
}

TEST(Reslice, BadInputThrowsArgument) {
  const Volume v = ramp_volume();
  const SlicePlane probe = make_plane(SliceOrientation::axial, 0);
  EXPECT_THROW(plane_position_of_index(v, probe, 16), Error);
  EXPECT_THROW(reslice(v, make_plane(SliceOrientation::axial, 100)), Error);  // misses the box
  EXPECT_THROW(make_plane(SliceOrientation::oblique, 0, {0, 0, 0}), Error);
  ResliceParams p;
  p.slab_mm = -1;
  EXPECT_THROW(reslice(v, probe, p), Error);
  EXPECT_THROW(window_level(reslice(v, probe), 0, 0), Error);
}

TEST(SliceCli, WritesTheAxialSliceAndRejectsBadOptions) {
  const auto dir = test::temp_dir();
  const std::string png = (dir / "axial.png").string();
  std::string out;
  ASSERT_EQ(test::run_cli("slice --phantom sphere --phantom-size 40 --plane axial --index 20 -o '" + png + "'", &out), 0)
      << out;
  const Image8 img = read_png(png);
  EXPECT_EQ(img.width, 40);
  EXPECT_EQ(img.height, 40);
  EXPECT_NE(test::run_cli("slice --phantom sphere --phantom-size 40 --index 99 -o '" + png + "'", &out), 0);
  EXPECT_NE(out.find("slice index 99"), std::string::npos) << out;
  EXPECT_EQ(test::run_cli("slice --phantom sphere --plane oblique -o '" + png + "'", &out), 2);
  EXPECT_EQ(test::run_cli("slice --phantom sphere --plane wrong -o '" + png + "'", &out), 2);
}

}  // namespace
}  // namespace dasray
