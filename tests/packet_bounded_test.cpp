// The bounded DAS rule in the packet core (src/render/packet/march_das_bounded_packet.cpp)
// against its scalar reference (march_das_bounded): the same image, depths and counters, bit
// for bit, on both SIMD widths, on random views with and without pre-integration, das and
// das-iso, skipping and shading on and off, both gradient formats and the three voxel types,
// and on a real scan.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include "dasray/io.h"
#include "dasray/names.h"
#include "dasray/phantom.h"
#include "dasray/render.h"
#include "packet_test_support.h"
#include "test_support.h"

namespace dasray {
namespace {

using test::Restore;

// Two overlapping balls with a soft rim and a speckled core: flat air, sharp edges, ramps and
// thin features, on a grid of the given type (uint8 scaled into 0..255).
Volume two_balls(ScalarType type, Dims dims, std::uint32_t seed) {
  Volume v(dims, type, {1.0, 0.8, 1.3}, {4, -2, 7});
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> speckle(0, 1);
  const double base = type == ScalarType::int16 ? -1000 : 0, scale = type == ScalarType::uint8 ? 0.1 : 1;
  for (std::int64_t k = 0; k < dims.z; ++k)
    for (std::int64_t j = 0; j < dims.y; ++j)
      for (std::int64_t i = 0; i < dims.x; ++i) {
        const double x = double(i) / dims.x - 0.4, y = double(j) / dims.y - 0.5, z = double(k) / dims.z - 0.5;
        const double a = std::sqrt(x * x + y * y + z * z), b = std::sqrt((x - 0.25) * (x - 0.25) + y * y + z * z);
        double value = 1200 * std::clamp((0.3 - a) / 0.05, 0.0, 1.0) + 900 * std::clamp((0.22 - b) / 0.02, 0.0, 1.0);
        if (a < 0.15 && speckle(rng) < 0.1) value += 1000;
        v.set_value(i, j, k, base + scale * value);
      }
  v.update_range();
  return v;
}

RenderParams random_bounded_params(std::mt19937& rng, const Volume& v) {
  std::uniform_real_distribution<double> u(0, 1);
  RenderParams p;
  p.width = 36 + int(u(rng) * 30);
  p.height = 32 + int(u(rng) * 30);
  p.camera.azimuth_deg = u(rng) * 360;
  p.camera.elevation_deg = u(rng) * 180 - 90;
  p.camera.zoom = 0.8 + u(rng) * 2;
  p.camera.pan_x = u(rng) * 1.2 - 0.6;
  p.camera.orthographic = u(rng) < 0.3;
  p.jitter = u(rng) < 0.7;
  p.early_termination = u(rng) < 0.8;
  p.empty_space_skipping = u(rng) < 0.7;
  p.shading.enabled = u(rng) < 0.8;
  p.exact_gradients = u(rng) < 0.35;
  p.mode = u(rng) < 0.75 ? RenderMode::das : RenderMode::das_iso;
  p.das.rule = DasRule::bounded;
  p.preintegrate = p.mode == RenderMode::das && u(rng) < 0.6;
  p.das.d1 = 0.25 + u(rng) * 0.5;
  p.das.tolerance = u(rng) < 0.5 ? 0.001 : 0.02;
  p.threads = 2;
  if (u(rng) < 0.3) {
    const Dims d = v.dims();
    const double ax = u(rng) * d.x / 2, ay = u(rng) * d.y / 2, az = u(rng) * d.z / 2;
    p.crop = CropBox{ax, ax + 2 + u(rng) * d.x / 2, ay, ay + 2 + u(rng) * d.y / 2, az, az + 2 + u(rng) * d.z / 2};
  }
  if (u(rng) < 0.3) p.clip = ClipPlane{{u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5}, u(rng) * 20 - 10};
  return p;
}

// The packet render and the scalar one: bit for bit. Returns whether the view met the volume.
bool expect_same_as_scalar(const Volume& v, const TransferFunction& tf, const RenderParams& p, const std::string& what) {
  set_packet_core(true);
  const RenderResult packet = render(v, tf, p);
  set_packet_core(false);
  const RenderResult scalar = render(v, tf, p);
  test::expect_packet_equals_scalar(packet, scalar, what);
  return scalar.stats.samples > 0;
}

void compare_random_views(const char* target, int expected_lanes) {
  Restore restore;
  if (!set_packet_target(target)) GTEST_SKIP() << target << " is not available on this CPU: skipping";
  ASSERT_EQ(packet_core_lanes(), expected_lanes);
  std::mt19937 rng(130 + expected_lanes);
  int compared = 0, preintegrated = 0;
  for (ScalarType type : {ScalarType::int16, ScalarType::uint16, ScalarType::uint8}) {
    const Volume v = two_balls(type, {39, 31, 27}, 5u + unsigned(type));
    const float lo = type == ScalarType::int16 ? -1000 : 0, top = type == ScalarType::uint8 ? 310 : 3100;
    const TransferFunction tf({{lo + top * 0.15f, {0.8f, 0.5f, 0.4f, 0.0f}},
                               {lo + top * 0.3f, {0.9f, 0.7f, 0.5f, 0.15f}},
                               {lo + top * 0.6f, {1, 0.95f, 0.9f, 0.6f}}});
    for (int view = 0; view < 20; ++view) {
      const RenderParams p = random_bounded_params(rng, v);
      const bool met = expect_same_as_scalar(v, tf, p,
                                             std::string(target) + " view " + std::to_string(view) + " " +
                                                 render_mode_name(p.mode) + (p.preintegrate ? " preint" : "") +
                                                 " type " + std::string(scalar_name(type)));
      compared += met;
      preintegrated += met && p.preintegrate;
    }
  }
  EXPECT_GE(compared, 40) << "too few views met the volume";
  EXPECT_GE(preintegrated, 10);
  std::printf("%s (%d lanes): %d random bounded-rule views (%d pre-integrated), bit-identical to the scalar path\n",
              target, expected_lanes, compared, preintegrated);
}

TEST(PacketBounded, Avx2MatchesScalarOnRandomViews) { compare_random_views("avx2", 8); }
TEST(PacketBounded, Avx512MatchesScalarOnRandomViews) { compare_random_views("avx512", 16); }

TEST(PacketBounded, RealScanMatchesScalarAndIsThreadCountIndependent) {
  Restore restore;
  if (!packet_core_available()) GTEST_SKIP() << "no AVX2: the packet core is not used on this CPU";
  DASRAY_REQUIRE_SHARED_DATA(dir);
  const Volume v = read_volume(dir / "ct_head_invesalius_0051" / "ct0051.nhdr");
  const TransferFunction tf = make_preset("ct-bone", v);
  RenderParams p;
  p.mode = RenderMode::das;
  p.das.rule = DasRule::bounded;
  p.das.d1 = 0.5;
  p.preintegrate = true;
  p.width = p.height = 96;
  p.camera.azimuth_deg = 20;
  p.camera.elevation_deg = 10;
  p.threads = 1;
  set_packet_core(true);
  const RenderResult one = render(v, tf, p);
  p.threads = 2;
  EXPECT_EQ(one.image.pixels, render(v, tf, p).image.pixels);
  expect_same_as_scalar(v, tf, p, "head CT, pre-integrated");
  p.preintegrate = false;
  expect_same_as_scalar(v, tf, p, "head CT");
  p.mode = RenderMode::das_iso;
  expect_same_as_scalar(v, tf, p, "head CT, das-iso");
}

// Pre-integrated fixed steps (march_fixed_preint_packet.cpp) against march_fixed_preintegrated.
void compare_random_fixed_preint_views(const char* target, int expected_lanes) {
  Restore restore;
  if (!set_packet_target(target)) GTEST_SKIP() << target << " is not available on this CPU: skipping";
  ASSERT_EQ(packet_core_lanes(), expected_lanes);
  std::mt19937 rng(230 + expected_lanes);
  int compared = 0;
  for (ScalarType type : {ScalarType::int16, ScalarType::uint16, ScalarType::uint8}) {
    const Volume v = two_balls(type, {39, 31, 27}, 9u + unsigned(type));
    const float lo = type == ScalarType::int16 ? -1000 : 0, top = type == ScalarType::uint8 ? 310 : 3100;
    const TransferFunction tf({{lo + top * 0.15f, {0.8f, 0.5f, 0.4f, 0.0f}},
                               {lo + top * 0.3f, {0.9f, 0.7f, 0.5f, 0.15f}},
                               {lo + top * 0.6f, {1, 0.95f, 0.9f, 0.6f}}});
    for (int view = 0; view < 12; ++view) {
      RenderParams p = random_bounded_params(rng, v);
      p.mode = RenderMode::fixed;
      p.preintegrate = true;
      p.step_voxels = 0.3 + 0.9 * std::uniform_real_distribution<double>(0, 1)(rng);
      compared += expect_same_as_scalar(v, tf, p, std::string(target) + " fixed preint view " + std::to_string(view));
    }
  }
  EXPECT_GE(compared, 24);
}

TEST(PacketFixedPreint, Avx2MatchesScalarOnRandomViews) { compare_random_fixed_preint_views("avx2", 8); }
TEST(PacketFixedPreint, Avx512MatchesScalarOnRandomViews) { compare_random_fixed_preint_views("avx512", 16); }

TEST(PacketFixedPreint, RealScanMatchesScalar) {
  Restore restore;
  if (!packet_core_available()) GTEST_SKIP() << "no AVX2: the packet core is not used on this CPU";
  DASRAY_REQUIRE_SHARED_DATA(dir);
  const Volume v = read_volume(dir / "ct_chest_lidc2" / "LIDC2.mha");
  const TransferFunction tf = make_preset("gray", v);
  RenderParams p;
  p.width = p.height = 96;
  p.camera.azimuth_deg = 20, p.camera.elevation_deg = 10;
  p.mode = RenderMode::fixed;
  p.preintegrate = true;
  expect_same_as_scalar(v, tf, p, "chest CT, fixed pre-integrated");
  p.empty_space_skipping = false;
  expect_same_as_scalar(v, tf, p, "chest CT, fixed pre-integrated, no skipping");
}

// Which pre-integrated renders run in lanes: fixed steps and the bounded rule; the paper's
// rule and central-difference shading stay scalar.
TEST(PacketBounded, PreintegratedRendersInLanesWhereTheyCan) {
  Restore restore;
  if (!packet_core_available()) GTEST_SKIP() << "no AVX2: the packet core is not used on this CPU";
  const Volume v = make_shepp_logan(48);
  const TransferFunction tf = make_preset("ct-bone", v);
  RenderParams p;
  p.width = p.height = 32;
  p.preintegrate = true;
  EXPECT_GT(render(v, tf, p).stats.packet_lane_steps, 0);
  p.mode = RenderMode::das;
  EXPECT_EQ(render(v, tf, p).stats.packet_lane_steps, 0);
  p.das.rule = DasRule::bounded;
  EXPECT_GT(render(v, tf, p).stats.packet_lane_steps, 0);
  p.shade_from_table = false;  // shading by central differences of the field: scalar
  EXPECT_EQ(render(v, tf, p).stats.packet_lane_steps, 0);
}

}  // namespace
}  // namespace dasray
