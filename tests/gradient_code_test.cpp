// The compact gradient code (gradient_code.h) and the compact GradientTable: the worst
// direction error over many random gradients, the length error, exact zeros and axes, the
// table's 3 bytes a voxel, and its lookups against the exact int16 x 3 table.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "dasray/gradient_code.h"
#include "dasray/gradient_table.h"
#include "dasray/phantom.h"
#include "dasray/render.h"
#include "render/packet/gradient_encode.h"

namespace dasray {
namespace {

using gradient_code::angular_error_deg;
using gradient_code::decode;
using gradient_code::encode;

double length(Vec3f g) { return std::sqrt(double(g.x) * g.x + double(g.y) * g.y + double(g.z) * g.z); }

// Directions uniform on the sphere, lengths over the range a table uses (1 .. 11585 units; a table's are at most
// range / 2 * sqrt(3) = 14189).
TEST(GradientCode, WorstAngularAndLengthErrorOverRandomGradients) {
  std::mt19937 rng(5);
  std::normal_distribution<float> n(0, 1);
  std::uniform_real_distribution<float> e(0, 13.5f);
  double worst = 0, sum = 0, worst_length = 0;
  const int count = 400000;
  for (int i = 0; i < count; ++i) {
    const float x = n(rng), y = n(rng), z = n(rng);
    const float l = std::sqrt(x * x + y * y + z * z);
    if (l == 0) continue;
    const float s = std::exp2(e(rng)) / l;
    const float gx = x * s, gy = y * s, gz = z * s;
    const double a = angular_error_deg(gx, gy, gz, 1.0f);
    worst = std::max(worst, a);
    sum += a;
    const double want = std::sqrt(double(gx) * gx + double(gy) * gy + double(gz) * gz);
    worst_length = std::max(worst_length, std::fabs(length(decode(encode(gx, gy, gz, 1.0f))) - want) / want);
  }
  std::printf("compact gradient code: mean %.3f deg, worst %.3f deg, worst length error %.4f\n", sum / count, worst,
              worst_length);
  EXPECT_LT(worst, 1.0);        // 8 + 8 bit octahedral with rounding: ~0.9 degrees
  EXPECT_LT(sum / count, 0.4);  // ~0.3 degrees
  EXPECT_LT(worst_length, 1.0 / 32 + 1e-4);  // 4 mantissa bits, rounded
}

// The table build's SIMD encoder gives the scalar encode's codes bit for bit, on every
// target the CPU has (AVX-512, AVX2) and the scalar fallback, tails included.
TEST(GradientCode, SimdEncoderMatchesScalarEncode) {
  std::mt19937 rng(9);
  std::normal_distribution<float> n(0, 1);
  std::uniform_real_distribution<float> e(-3, 16);
  const int count = 20011;  // not a multiple of any lane count
  std::vector<float> gx(count), gy(count), gz(count);
  for (int i = 0; i < count; ++i) {
    const float s = std::exp2(e(rng));
    gx[i] = n(rng) * s, gy[i] = n(rng) * s, gz[i] = n(rng) * s;
    if (i % 97 == 0) gx[i] = gy[i] = gz[i] = 0;  // zero gradients
    if (i % 89 == 0) gx[i] = gy[i] = 0;          // the poles
    if (i % 83 == 0) gz[i] = -0.0f;              // the equator, negative zero
  }
  int targets = 0;
  for (const char* target : {"avx512", "avx2", "auto"}) {
    if (!set_packet_target(target)) continue;
    std::vector<std::uint32_t> codes(count);
    packet::encode_gradients(gx.data(), gy.data(), gz.data(), count, 1.0f / 3.0f, codes.data());
    int differ = 0;
    for (int i = 0; i < count; ++i) differ += codes[i] != gradient_code::encode(gx[i], gy[i], gz[i], 1.0f / 3.0f);
    EXPECT_EQ(differ, 0) << target;
    ++targets;
  }
  set_packet_target("auto");
  EXPECT_GE(targets, 1);
}

TEST(GradientCode, ZeroAxesAndTinyLengths) {
  EXPECT_EQ(encode(0, 0, 0, 1), 0u);
  const Vec3f zero = decode(0);
  EXPECT_EQ(length(zero), 0.0);
  // Axes decode to axes exactly (the octahedron's corners), both signs, either hemisphere.
  for (int a = 0; a < 3; ++a)
    for (float sign : {1.0f, -1.0f}) {
      float g[3] = {0, 0, 0};
      g[a] = sign * 48.0f;
      const Vec3f d = decode(encode(g[0], g[1], g[2], 1.0f));
      EXPECT_EQ(d.x, g[0]);
      EXPECT_EQ(d.y, g[1]);
      EXPECT_EQ(d.z, g[2]);
    }
  // Below half a unit the code is zero; from one unit up it is kept.
  EXPECT_EQ(encode(0.4f, 0, 0, 1), 0u);
  EXPECT_NEAR(decode(encode(1.0f, 0, 0, 1)).x, 1.0f, 1e-6);
  // Beyond the largest length the code saturates instead of wrapping.
  EXPECT_EQ(decode(encode(1e6f, 0, 0, 1)).x, 31744.0f);
}

// A ramp's gradient is the same everywhere: the compact table holds it within the code's
// error, nearest and trilinear alike, and is 3 bytes a voxel.
TEST(GradientCode, CompactTableOfARamp) {
  Volume v({12, 10, 9}, ScalarType::int16, {1, 1, 1});
  for (int k = 0; k < 9; ++k)
    for (int j = 0; j < 10; ++j)
      for (int i = 0; i < 12; ++i) v.set_value(i, j, k, 3.0 * i - 2.0 * j + 5.0 * k);
  v.update_range();
  const GradientTable table(v);
  EXPECT_EQ(table.format(), GradientFormat::compact);
  EXPECT_EQ(table.bytes(), std::size_t(12 * 10 * 9 * 3));
  EXPECT_EQ(GradientTable(v, GradientFormat::exact).bytes(), std::size_t(12 * 10 * 9 * 6));
  const Vec3f want{3, -2, 5};
  // Interior points: at the faces the differences are one-sided (half the slope), as exact.
  for (Vec3f p : {Vec3f{5.3f, 4.1f, 3.7f}, Vec3f{2.5f, 6.2f, 5.9f}, Vec3f{6.0f, 5.0f, 4.0f}}) {
    for (const Vec3f g : {table.nearest(p), table.trilinear(p)}) {
      const double c = (g.x * want.x + g.y * want.y + g.z * want.z) / (length(g) * length(want));
      EXPECT_LT(std::acos(std::min(1.0, c)) * 180 / M_PI, 1.0);
      EXPECT_NEAR(length(g), length(want), length(want) / 32 + 1e-3);
    }
  }
}

// On the phantom (sharp edges, flat regions) the compact table's trilinear gradient stays
// within the code's error of the exact table's, relative to the largest corner gradient it
// interpolates (where corners of opposite sign nearly cancel, the direction of the small sum
// is not defined better than that), points the same way where it is not such a sum, and is
// zero where the exact one is.
TEST(GradientCode, CompactTableFollowsTheExactTable) {
  const Volume v = make_shepp_logan(48);
  const GradientTable exact(v, GradientFormat::exact), compact(v, GradientFormat::compact);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0, 46.99f);
  double worst_relative = 0, worst_angle = 0;
  int surfaces = 0;
  for (int i = 0; i < 20000; ++i) {
    const Vec3f p{u(rng), u(rng), u(rng)};
    const Vec3f a = exact.trilinear(p), b = compact.trilinear(p);
    double corner_max = 0;
    for (int c = 0; c < 8; ++c)
      corner_max = std::max(corner_max, length(exact.at(int(p.x) + (c & 1), int(p.y) + (c >> 1 & 1), int(p.z) + (c >> 2))));
    if (corner_max == 0) {
      EXPECT_EQ(length(b), 0.0);
      continue;
    }
    const Vec3f d{b.x - a.x, b.y - a.y, b.z - a.z};
    worst_relative = std::max(worst_relative, length(d) / corner_max);
    if (length(a) < 0.5 * corner_max) continue;
    const double c = (double(a.x) * b.x + double(a.y) * b.y + double(a.z) * b.z) / (length(a) * length(b));
    worst_angle = std::max(worst_angle, std::acos(std::min(1.0, c)) * 180 / M_PI);
    ++surfaces;
  }
  std::printf("phantom: worst error %.4f of the largest corner; worst direction error %.3f deg at %d surface samples\n",
              worst_relative, worst_angle, surfaces);
  EXPECT_GT(surfaces, 1000);
  EXPECT_LT(worst_relative, 1.0 / 32 + 0.0175);  // length rounding + 1 degree
  EXPECT_LT(worst_angle, 2.5);
}

}  // namespace
}  // namespace dasray
