// The packet core (src/render/packet/) against the scalar per-ray path, its reference: the
// same image, bit for bit (tolerance 0), and the same sample counts, on both SIMD widths, on
// random views that graze the volume's faces, with crop boxes, clip planes, jitter, shading
// on and off, skipping on and off, every mode the core knows (fixed, mip, iso, das, das-iso), both gradient formats (exact int16 x 3, compact codes) and
// 16-bit volumes of both signs. Modes the core does not
// know must fall back to the scalar path.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>
#include <string>

#include "dasray/phantom.h"
#include "dasray/render.h"
#include "packet_test_support.h"
#include "render/packet/das_alpha.h"

namespace dasray {
namespace {

using test::Restore;

// Noise plus a smooth blob, so the field has sharp and flat parts, empty cells and occupied ones.
Volume noisy_volume(ScalarType type, Dims dims, std::uint32_t seed) {
  Volume v(dims, type, {0.9, 1.1, 1.4}, {-10, 5, 3});
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> noise(-150, 150);
  const double base = type == ScalarType::int16 ? -1000 : 0;
  const double scale = type == ScalarType::uint8 ? 0.1 : 1;  // uint8: the same shapes in 0..255
  for (std::int64_t k = 0; k < dims.z; ++k)
    for (std::int64_t j = 0; j < dims.y; ++j)
      for (std::int64_t i = 0; i < dims.x; ++i) {
        const double x = (i - dims.x / 2.0) / dims.x, y = (j - dims.y / 2.0) / dims.y, z = (k - dims.z / 2.0) / dims.z;
        const double r2 = x * x + y * y + z * z;
        const double blob = r2 < 0.12 ? 2200 * (0.12 - r2) / 0.12 : 0;
        v.set_value(i, j, k, base + scale * (blob + (r2 < 0.2 ? noise(rng) + 150 : 0) + (i == 0 || k == dims.z - 1 ? 1800 : 0)));
      }
  v.update_range();
  return v;
}

TransferFunction ramp_tf() {
  return TransferFunction({{-1000, {0, 0, 0, 0}},
                           {-200, {0.8f, 0.5f, 0.4f, 0.0f}},
                           {100, {0.9f, 0.6f, 0.5f, 0.05f}},
                           {700, {1, 0.95f, 0.9f, 0.4f}},
                           {2000, {1, 1, 1, 0.9f}}});
}

RenderParams random_params(std::mt19937& rng, const Volume& v) {
  std::uniform_real_distribution<double> u(0, 1);
  RenderParams p;
  p.width = 40 + int(u(rng) * 30);
  p.height = 36 + int(u(rng) * 30);
  p.camera.azimuth_deg = u(rng) * 360;
  p.camera.elevation_deg = u(rng) * 180 - 90;
  p.camera.zoom = 0.8 + u(rng) * 2.5;           // zoomed in: many rays meet the faces or miss
  p.camera.pan_x = u(rng) * 1.6 - 0.8;
  p.camera.pan_y = u(rng) * 1.6 - 0.8;
  p.camera.orthographic = u(rng) < 0.3;
  p.step_voxels = 0.3 + u(rng) * 1.2;
  p.jitter = u(rng) < 0.7;
  p.early_termination = u(rng) < 0.8;
  p.termination_opacity = 0.9 + u(rng) * 0.099;
  p.empty_space_skipping = u(rng) < 0.7;
  p.shading.enabled = u(rng) < 0.8;
  p.exact_gradients = u(rng) < 0.35;  // both gradient formats, each with its own scalar reference
  const double m = u(rng);
  p.mode = m < 0.12 ? RenderMode::mip
           : m < 0.37 ? RenderMode::das
           : m < 0.5  ? RenderMode::das_iso
           : m < 0.68 ? RenderMode::iso
                      : RenderMode::fixed;
  // iso: the TF's first opaque value, or a value drawn from the volume's range.
  if (p.mode == RenderMode::iso && u(rng) < 0.5) p.isovalue = v.value_min() + u(rng) * (v.value_max() - v.value_min());
  p.threads = 2;
  const Dims d = v.dims();
  if (u(rng) < 0.4) {
    const double ax = u(rng) * d.x / 2, ay = u(rng) * d.y / 2, az = u(rng) * d.z / 2;
    p.crop = CropBox{ax, ax + 2 + u(rng) * d.x / 2, ay, ay + 2 + u(rng) * d.y / 2, az, az + 2 + u(rng) * d.z / 2};
  }
  if (u(rng) < 0.4) p.clip = ClipPlane{{u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5}, u(rng) * 20 - 10};
  return p;
}

void expect_same(const RenderResult& packet, const RenderResult& scalar, const std::string& what) {
  test::expect_packet_equals_scalar(packet, scalar, what);
}

void compare_random_views(const char* target, int expected_lanes) {
  Restore restore;
  if (!set_packet_target(target)) GTEST_SKIP() << target << " is not available on this CPU: skipping";
  ASSERT_EQ(packet_core_lanes(), expected_lanes);
  std::mt19937 rng(12 + expected_lanes);
  int compared = 0;
  for (ScalarType type : {ScalarType::int16, ScalarType::uint16, ScalarType::uint8}) {
    const Volume v = noisy_volume(type, {37, 29, 23}, 7u + unsigned(type));
    const float top = type == ScalarType::uint8 ? 240 : 2400;
    const TransferFunction tf = type == ScalarType::int16
                                    ? ramp_tf()
                                    : TransferFunction({{0, {0, 0, 0, 0}}, {top / 6, {0.5f, 0.7f, 0.9f, 0.1f}},
                                                        {top, {1, 1, 1, 0.8f}}});
    for (int view = 0; view < 24; ++view) {
      const RenderParams p = random_params(rng, v);
      set_packet_core(true);
      const RenderResult packet = render(v, tf, p);
      set_packet_core(false);
      const RenderResult scalar = render(v, tf, p);
      expect_same(packet, scalar, std::string(target) + " view " + std::to_string(view) + " mode " +
                                      std::to_string(int(p.mode)) + " type " + std::string(scalar_name(type)) +
                                      (p.exact_gradients ? " exact" : " compact"));
      compared += scalar.stats.samples > 0;
    }
  }
  EXPECT_GE(compared, 45) << "too few views met the volume";
  std::printf("%s (%d lanes): %d random views that met the volume, bit-identical to the scalar path\n", target,
              expected_lanes, compared);
}

TEST(PacketCore, Avx2MatchesScalarOnRandomViews) { compare_random_views("avx2", 8); }
TEST(PacketCore, Avx512MatchesScalarOnRandomViews) { compare_random_views("avx512", 16); }

TEST(PacketCore, PhantomMatchesScalarAndIsThreadCountIndependent) {
  Restore restore;
  if (!packet_core_available()) GTEST_SKIP() << "no AVX2: the packet core is not used on this CPU";
  const Volume v = make_shepp_logan(80);
  const TransferFunction tf = make_preset("ct-bone", v);
  for (RenderMode mode : {RenderMode::fixed, RenderMode::iso, RenderMode::das, RenderMode::das_iso, RenderMode::mip}) {
    RenderParams p;
    p.mode = mode;
    p.width = p.height = 96;
    p.camera.azimuth_deg = 40;
    p.threads = 1;
    set_packet_core(true);
    const RenderResult one = render(v, tf, p);
    p.threads = 2;
    const RenderResult two = render(v, tf, p);
    EXPECT_EQ(one.image.pixels, two.image.pixels) << "mode " << int(mode);
    set_packet_core(false);
    expect_same(two, render(v, tf, p), "phantom mode " + std::to_string(int(mode)));
    const double used = double(two.stats.packet_busy_lane_steps) / double(two.stats.packet_lane_steps);
    EXPECT_GT(used, 0.5) << "lane utilisation";
    std::printf("phantom, mode %d: lane utilisation %.1f %%\n", int(mode), 100 * used);
  }
}

// The packet core reads a cell's two x-adjacent gradient codes in one 8-byte read; at the far
// corner's cell that read starts at the second-last voxel's code and ends 2 bytes past the
// last one, inside the code table's padding. These volumes have 699 050 voxels, so the table
// with its padding fills one 2 MiB page exactly and a read past the padding leaves the
// allocation (ASan reports it); the camera frames the far corner, where those reads happen.
// DAS's piece opacity takes expf in lanes (das_alpha-inl.h): std::exp's bits on each target,
// over the arguments DAS gives it (-88.7 .. -0, every 97th float) and the positive floats up to 88.
TEST(PacketCore, LaneExpfIsStdExpBitForBit) {
  Restore restore;
  for (const char* target : {"avx2", "avx512"}) {
    if (!set_packet_target(target)) continue;
    const std::int64_t negative = packet::expf_lane_mismatches(0x80000000u, 0xc2b17218u, 97);
#if defined(__GLIBC__) && (__GLIBC__ > 2 || __GLIBC_MINOR__ >= 28)
    EXPECT_GE(negative, 0) << target << ": glibc's expf, yet the lanes fell back to std::exp";
#endif
    if (negative < 0) {
      std::printf("%s: std::exp per lane (no FMA lanes, or a libm other than glibc's FMA expf)\n", target);
      continue;
    }
    EXPECT_EQ(negative, 0) << target;
    EXPECT_EQ(packet::expf_lane_mismatches(0x00000000u, 0x42b17218u, 997), 0) << target;
    std::printf("%s: the lane expf is std::exp bit for bit on every 97th float of -88.7 .. -0\n", target);
  }
}

TEST(PacketCore, PairGathersAtTheLastVoxelStayInsideTheCodeTable) {
  Restore restore;
  if (!packet_core_available()) GTEST_SKIP() << "no AVX2: the packet core is not used on this CPU";
  for (const Dims dims : {Dims{50, 341, 41}, Dims{2, 25, 13981}}) {
    ASSERT_EQ(dims.voxel_count(), 699050);
    const Volume v = noisy_volume(ScalarType::int16, dims, 5u);
    RenderParams p;
    p.width = p.height = 32;
    p.camera.azimuth_deg = 30;
    p.camera.elevation_deg = 20;
    const double x1 = double(dims.x - 1), y1 = double(dims.y - 1), z1 = double(dims.z - 1);
    p.crop = CropBox{x1 - 1, x1, y1 - 2, y1, z1 - 2, z1};
    const Vec3 s = v.spacing_mm();  // frame the crop: every ray meets it
    p.camera.fit_center_mm = v.origin_mm() + Vec3{(x1 - 1) * s.x, (y1 - 1) * s.y, (z1 - 1) * s.z};
    p.camera.fit_radius_mm = 4;
    set_packet_core(true);
    const RenderResult packet = render(v, ramp_tf(), p);
    EXPECT_GT(packet.stats.packet_lane_steps, 0) << "the packet core ran";
    set_packet_core(false);
    expect_same(packet, render(v, ramp_tf(), p), "far corner of " + std::to_string(dims.x) + " x " +
                                                     std::to_string(dims.y) + " x " + std::to_string(dims.z));
  }
}

TEST(PacketCore, FallsBackToScalarForWhatItDoesNotKnow) {
  Restore restore;
  if (!packet_core_available()) GTEST_SKIP() << "no AVX2: the packet core is not used on this CPU";
  const Volume v = make_shepp_logan(48);
  const TransferFunction tf = make_preset("ct-bone", v);
  RenderParams p;
  p.width = p.height = 32;
  auto lane_steps = [&](auto set) {
    RenderParams q = p;
    set(&q);
    return render(v, tf, q).stats.packet_lane_steps;
  };
  EXPECT_GT(lane_steps([](RenderParams*) {}), 0);
  EXPECT_GT(lane_steps([](RenderParams* q) { q->mode = RenderMode::das; }), 0);
  EXPECT_GT(lane_steps([](RenderParams* q) { q->mode = RenderMode::das_iso; }), 0);
  EXPECT_EQ(lane_steps([](RenderParams* q) {
              q->mode = RenderMode::das;
              q->das.step_gradient = Filter::trilinear;
            }),
            0);
  EXPECT_GT(lane_steps([](RenderParams* q) { q->mode = RenderMode::mip; }), 0);
  EXPECT_GT(lane_steps([](RenderParams* q) { q->mode = RenderMode::iso; }), 0);
  EXPECT_EQ(lane_steps([](RenderParams* q) {
              q->mode = RenderMode::iso;
              q->shade_from_table = false;
            }),
            0);
  EXPECT_EQ(lane_steps([](RenderParams* q) { q->filter = Filter::nearest; }), 0);
  EXPECT_EQ(lane_steps([](RenderParams* q) { q->shade_from_table = false; }), 0);
  EXPECT_EQ(lane_steps([](RenderParams* q) { q->distance.fn = DistanceFunction::f1; }), 0);
  Volume f = make_sphere_distance(24, 8);  // float voxels
  RenderParams q = p;
  EXPECT_EQ(render(f, TransferFunction({{-1, {1, 1, 1, 0.5f}}, {1, {1, 1, 1, 0}}}), q).stats.packet_lane_steps, 0);
}

}  // namespace
}  // namespace dasray
