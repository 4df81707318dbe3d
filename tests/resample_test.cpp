// Resampling keeps the box and the field: a ramp stays the same ramp in world space.
#include <gtest/gtest.h>

#include "dasray/phantom.h"
#include "dasray/resample.h"

using namespace dasray;

namespace {
Vec3 world_of(const Volume& v, double i, double j, double k) {
  const Vec3 s = v.spacing_mm();
  return v.origin_mm() + v.direction() * Vec3{i * s.x, j * s.y, k * s.z};
}
}  // namespace

TEST(Resample, RampKeepsItsValueAtEveryWorldPoint) {
  Volume ramp = make_ramp({16, 12, 9}, 5.0, {2.0, -1.0, 0.5});
  ramp.set_spacing_mm({0.8, 1.0, 2.5});
  ramp.set_origin_mm({-10, 4, 7});
  const Volume up = resample(ramp, {32, 20, 27});
  EXPECT_DOUBLE_EQ(up.spacing_mm().x, 0.4);
  EXPECT_DOUBLE_EQ(up.spacing_mm().z, 2.5 * 9 / 27);
  // The box keeps its place: new voxel 0 sits a quarter voxel inside the old voxel 0 on x.
  for (auto [i, j, k] : {std::tuple{3, 4, 5}, {10, 0, 26}, {28, 17, 13}}) {
    const Vec3 w = world_of(up, i, j, k);
    const Vec3 s = ramp.spacing_mm();
    const Vec3 o = w - ramp.origin_mm();  // identity direction
    const double x = o.x / s.x, y = o.y / s.y, z = o.z / s.z;
    if (x < 0 || y < 0 || z < 0 || x > 15 || y > 11 || z > 8) continue;  // the clamped border
    EXPECT_NEAR(up.value_at(i, j, k), 5.0 + 2.0 * x - 1.0 * y + 0.5 * z, 1e-4) << i << "," << j << "," << k;
  }
}

TEST(Resample, IntegerTypesRoundAndSameDimsAreACopy) {
  Volume v({4, 4, 4}, ScalarType::int16);
  for (int k = 0; k < 4; ++k)
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 4; ++i) v.set_value(i, j, k, i * 100 - 150);
  v.update_range();
  const Volume same = resample(v, v.dims());
  for (int i = 0; i < 4; ++i) EXPECT_EQ(same.value_at(i, 2, 1), i * 100 - 150);
  const Volume half = resample(v, {2, 4, 4});  // samples x = 0.5 and 2.5
  EXPECT_EQ(half.value_at(0, 0, 0), -100);
  EXPECT_EQ(half.value_at(1, 0, 0), 100);
}
