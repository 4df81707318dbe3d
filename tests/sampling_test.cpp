// Reconstruction filters and gradients on hand-made grids with worked-out answers.
#include <gtest/gtest.h>

#include "dasray/phantom.h"
#include "dasray/sampling.h"

using namespace dasray;

namespace {
// 3x3x3 grid with value 100 i + 10 j + k + 1 except one spike, worked out by hand below.
Volume small_grid() {
  Volume v({3, 3, 3}, ScalarType::float32);
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 3; ++i) v.set_value(i, j, k, 100 * i + 10 * j + k + 1);
  v.set_value(1, 1, 1, 1000);
  v.update_range();
  return v;
}
}  // namespace

TEST(Trilinear, ReturnsTheVoxelAtGridPoints) {
  const Volume v = small_grid();
  const GridView<float> g(v);
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 3; ++i)
        EXPECT_FLOAT_EQ(sample_trilinear(g, {float(i), float(j), float(k)}), v.value_at(i, j, k));
}

TEST(Trilinear, CellCentreIsTheAverageOfEightCorners) {
  const Volume v = small_grid();
  const GridView<float> g(v);
  double sum = 0;
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 2; ++i) sum += v.value_at(i, j, k);
  EXPECT_FLOAT_EQ(sample_trilinear(g, {0.5f, 0.5f, 0.5f}), sum / 8);
  // By hand: corners 1,101,11,111,2,102,12 and the spike 1000 -> 1340 / 8 = 167.5.
  EXPECT_FLOAT_EQ(sample_trilinear(g, {0.5f, 0.5f, 0.5f}), 167.5f);
}

TEST(Trilinear, IsExactOnALinearRamp) {
  const Volume v = make_ramp({9, 7, 5}, 3.0, {2.0, -1.5, 0.25});
  const GridView<float> g(v);
  for (float x : {0.0f, 0.3f, 2.71f, 7.99f})
    for (float y : {0.0f, 1.25f, 5.5f})
      for (float z : {0.1f, 3.9f}) EXPECT_NEAR(sample_trilinear(g, {x, y, z}), 3 + 2 * x - 1.5 * y + 0.25 * z, 1e-4);
}

TEST(Trilinear, HalfVoxelBorderClampsToTheEdgeVoxel) {
  const Volume v = make_ramp({4, 4, 4}, 0.0, {1.0, 0.0, 0.0});
  const GridView<float> g(v);
  EXPECT_FLOAT_EQ(sample_trilinear(g, {-0.5f, 1.0f, 1.0f}), 0.0f);
  EXPECT_FLOAT_EQ(sample_trilinear(g, {3.5f, 1.0f, 1.0f}), 3.0f);
}

TEST(Nearest, RoundsToTheClosestVoxel) {
  const Volume v = small_grid();
  const GridView<float> g(v);
  EXPECT_FLOAT_EQ(sample_nearest(g, {0.4f, 0.6f, 1.4f}), v.value_at(0, 1, 1));
  EXPECT_FLOAT_EQ(sample_nearest(g, {1.6f, 1.49f, 0.51f}), v.value_at(2, 1, 1));
  EXPECT_FLOAT_EQ(sample_nearest(g, {-0.5f, 2.5f, 2.2f}), v.value_at(0, 2, 2));
}

TEST(Gradient, CentralDifferenceOfARampIsExact) {
  const Volume v = make_ramp({8, 8, 8}, 1.0, {0.5, -2.0, 3.0});
  // Eq. 10 is exact at interior voxels; at a face the clamped neighbour is the edge voxel, so
  // the difference over two voxels sees half the slope (as the reconstructed field does).
  for (int i : {1, 3, 6}) {
    const Vec3 g = voxel_gradient(v, i, 4, 3);
    EXPECT_NEAR(g.x, 0.5, 1e-6);
    EXPECT_NEAR(g.y, -2.0, 1e-6);
    EXPECT_NEAR(g.z, 3.0, 1e-6);
  }
  for (int i : {0, 7}) EXPECT_NEAR(voxel_gradient(v, i, 4, 3).x, 0.25, 1e-6) << "face voxel " << i;
  EXPECT_NEAR(voxel_gradient(v, 3, 4, 7).z, 1.5, 1e-6);
  const GridView<float> grid(v);
  const Vec3f gp = gradient_central<float, Filter::trilinear>(grid, {3.3f, 2.7f, 4.1f});
  EXPECT_NEAR(gp.x, 0.5, 1e-4);
  EXPECT_NEAR(gp.y, -2.0, 1e-4);
  EXPECT_NEAR(gp.z, 3.0, 1e-4);
}

TEST(Gradient, OfASpherePointsRadially) {
  const Volume v = make_sphere_distance(33, 10.0);
  const Vec3 centre{16, 16, 16};
  for (Vec3 p : {Vec3{26, 16, 16}, Vec3{16, 5, 16}, Vec3{22, 22, 10}, Vec3{9, 20, 25}}) {
    const Vec3 g = normalize(voxel_gradient(v, int(p.x), int(p.y), int(p.z)));
    const Vec3 radial = normalize(p - centre);
    EXPECT_GT(dot(g, radial), 0.999) << p.x << "," << p.y << "," << p.z;
  }
}
