// ROI statistics on slices (what the viewer's circle ROI reads): a uniform region reads its
// value exactly, a ramp reads the mean of the voxels the circle covers (worked out by hand),
// pixels outside the volume are left out; and the slice panes' starting window.
#include <gtest/gtest.h>

#include <cmath>

#include "dasray/error.h"
#include "dasray/slice_stats.h"
#include "test_support.h"

namespace dasray {
namespace {

// 0 everywhere but a uniform block of 37 (x 4..15, y 4..15, all z), and the ramp v = x in row y = 0.
Volume block_volume() {
  Volume v({20, 20, 6}, ScalarType::int16, {0.5, 0.5, 2}, {0, 0, 0});
  for (int k = 0; k < 6; ++k)
    for (int j = 0; j < 20; ++j)
      for (int i = 0; i < 20; ++i) v.set_value(i, j, k, (i >= 4 && i < 16 && j >= 4 && j < 16) ? 37 : j == 0 ? i : 0);
  v.update_range();
  return v;
}

SliceImage axial(const Volume& v, int k) {
  return reslice(v, make_plane(SliceOrientation::axial, plane_position_of_index(v, make_plane(SliceOrientation::axial, 0), k)));
}

TEST(SliceStats, UniformRegionReadsItsValueExactly) {
  const Volume v = block_volume();
  const RegionStats s = circle_stats(axial(v, 3), {5, 5, 6}, 2.0);  // centre voxel (10,10), radius 4 px
  EXPECT_EQ(s.mean, 37);
  EXPECT_EQ(s.sd, 0);
  EXPECT_EQ(s.min, 37);
  EXPECT_EQ(s.max, 37);
  // Pixel centres within 4 px of a pixel centre: the lattice points of a radius-4 disc.
  EXPECT_EQ(s.count, 49);
  EXPECT_DOUBLE_EQ(s.area_mm2, 49 * 0.25);
}

TEST(SliceStats, RampRowReadsTheMeanOfTheCoveredVoxels) {
  const Volume v = block_volume();
  // Centre on voxel (2, 0), radius 1 px: (1,0) (2,0) (3,0) and (2,1); values 1, 2, 3 and 0.
  const RegionStats s = circle_stats(axial(v, 0), {1.0, 0, 0}, 0.5);
  EXPECT_EQ(s.count, 4);
  EXPECT_DOUBLE_EQ(s.mean, 1.5);
  EXPECT_DOUBLE_EQ(s.min, 0);
  EXPECT_DOUBLE_EQ(s.max, 3);
  EXPECT_DOUBLE_EQ(s.sd, std::sqrt((0.25 + 0.25 + 2.25 + 2.25) / 4));
}

TEST(SliceStats, PixelsOutsideTheVolumeAreLeftOut) {
  const Volume v = block_volume();
  // A circle around the corner voxel (0, 0): only the quarter inside the grid counts.
  const RegionStats s = circle_stats(axial(v, 0), {0, 0, 0}, 0.5);
  EXPECT_EQ(s.count, 3);  // (0,0) (1,0) (0,1)
  const RegionStats none = circle_stats(axial(v, 0), {-50, -50, 0}, 1);
  EXPECT_EQ(none.count, 0);
  EXPECT_THROW(circle_stats(axial(v, 0), {0, 0, 0}, -1), Error);
  EXPECT_THROW(circle_stats(axial(v, 0), {0, 0, 0}, NAN), Error);
}

TEST(SliceStats, DefaultWindowFollowsTheFileThenHounsfieldThenTheRange) {
  const Volume v = block_volume();
  const WindowLevel range = default_slice_window(v);
  EXPECT_DOUBLE_EQ(range.width, 37);
  EXPECT_DOUBLE_EQ(range.center, 18.5);
  MedicalInfo info;
  info.default_window = WindowLevel{300, 1500};
  EXPECT_DOUBLE_EQ(default_slice_window(v, &info).width, 1500);
  Volume ct({4, 4, 4}, ScalarType::int16, {1, 1, 1}, {0, 0, 0});
  ct.set_value(0, 0, 0, -1024);
  ct.set_value(1, 0, 0, 1500);
  ct.update_range();
  EXPECT_DOUBLE_EQ(default_slice_window(ct).width, 400);
  EXPECT_DOUBLE_EQ(default_slice_window(ct).center, 40);
}

}  // namespace
}  // namespace dasray
