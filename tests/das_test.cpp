// Ray-casting DAS: eq. 9's branches, Algorithm 1, das-iso accuracy, DAS against the fine
// fixed-step reference, and the gradient table.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "dasray/das.h"
#include "dasray/gradient_table.h"
#include "dasray/phantom.h"
#include "dasray/prepared_volume.h"
#include "dasray/render.h"
#include "render_test_support.h"

using namespace dasray;

TEST(DasStep, EveryBranchOfEquationNine) {
  const float d1 = 0.25f, d2 = 4.0f;
  // x = (T - g) / g'
  EXPECT_FLOAT_EQ(das_step(10, 9.9f, 1.0f, d1, d2), d1);    // 0 <= x = 0.1 <= D1
  EXPECT_FLOAT_EQ(das_step(10, 10.0f, 1.0f, d1, d2), d1);   // x = 0, on the surface
  EXPECT_FLOAT_EQ(das_step(10, 8.0f, 1.0f, d1, d2), 2.0f);  // D1 < x = 2 < D2
  EXPECT_FLOAT_EQ(das_step(10, 0.0f, 2.0f, d1, d2), 4.0f);  // x = 5 >= D2
  EXPECT_FLOAT_EQ(das_step(10, 6.0f, 1.0f, d1, d2), 4.0f);  // x = 4 == D2
  EXPECT_FLOAT_EQ(das_step(10, 12.0f, 1.0f, d1, d2), d2);   // x < 0: moving away from T
  EXPECT_FLOAT_EQ(das_step(10, 8.0f, -1.0f, d1, d2), d2);   // x < 0 the other way
}

TEST(DasStep, GuardsFlatDerivativeAndNaN) {
  const float d1 = 0.5f, d2 = 3.0f, nan = std::numeric_limits<float>::quiet_NaN();
  EXPECT_FLOAT_EQ(das_step(10, 0.0f, 0.0f, d1, d2), d2);       // grad · L = 0: no crossing predicted
  EXPECT_FLOAT_EQ(das_step(10, 0.0f, 1e-9f, d1, d2), d2);      // ≈ 0
  EXPECT_FLOAT_EQ(das_step(10, 10.0f, 0.0f, d1, d2), d1);      // 0 / 0 on the surface
  EXPECT_FLOAT_EQ(das_step(10, nan, 1.0f, d1, d2), d1);        // NaN value: safest step
  EXPECT_FLOAT_EQ(das_step(10, 0.0f, nan, d1, d2), d1);
  EXPECT_FLOAT_EQ(das_step(nan, 0.0f, 1.0f, d1, d2), d1);
}

TEST(Bisection, FindsTheCrossingOfARampWithinEpsilon) {
  // f(t) = 3 t - 2 crosses at 2/3; linear, so the final interpolation is exact.
  const auto f = [](float t) { return 3 * t - 2; };
  const Crossing c = bisect_crossing(f, 0.0f, f(0), 1.0f, f(1), 1e-3f, 50);
  EXPECT_NEAR(c.t, 2.0f / 3.0f, 1e-6);
  EXPECT_EQ(c.iterations, 10);  // 1 / 2^10 < 1e-3 <= 1 / 2^9
}

TEST(Bisection, FindsTheCrossingOfASphereWithinEpsilon) {
  // Distance to a sphere of radius 5 centred at 0 along a ray from -10: crossing at t = 5.
  const auto f = [](float t) { return std::fabs(t - 10.0f) - 5.0f; };
  const Crossing c = bisect_crossing(f, 3.0f, f(3), 7.5f, f(7.5f), 0.01f, 50);
  EXPECT_NEAR(c.t, 5.0f, 0.01f);
}

TEST(Bisection, RespectsAndReportsTheIterationCap) {
  int calls = 0;
  const auto f = [&](float t) {
    ++calls;
    return t * t * t - 0.3f;
  };
  const Crossing c = bisect_crossing(f, 0.0f, f(0), 1.0f, f(1), 1e-9f, 4);
  EXPECT_EQ(c.iterations, 4);
  EXPECT_EQ(calls, 2 + 4);
  EXPECT_NEAR(c.t, std::cbrt(0.3f), 1.0 / 16);  // within the last bracket
}

TEST(GradientTable, RampIsExactAndTrilinearLookupMatches) {
  const Volume v = make_ramp({12, 10, 8}, 5.0, {1.5, -0.5, 2.0});
  const GradientTable table(v, GradientFormat::exact);  // the compact codes: gradient_code_test
  for (Vec3f p : {Vec3f{1, 1, 1}, Vec3f{5.2f, 3.7f, 5.9f}, Vec3f{10, 8, 6}}) {  // interior: exact
    for (Vec3f g : {table.nearest(p), table.trilinear(p)}) {
      EXPECT_NEAR(g.x, 1.5, 1e-3);
      EXPECT_NEAR(g.y, -0.5, 1e-3);
      EXPECT_NEAR(g.z, 2.0, 1e-3);
    }
  }
  EXPECT_NEAR(table.nearest({0, 5, 4}).x, 0.75, 1e-3);  // a face: half the slope, as voxel_gradient
  EXPECT_EQ(table.bytes(), std::size_t(12 * 10 * 8 * 3 * 2));
}

// Every entry, faces included, is eq. 10 at that voxel to within half a quantisation step, and
// its trilinear lookup is gradient_central() of the trilinear field, faces included.
TEST(GradientTable, EveryVoxelMatchesVoxelGradient) {
  Volume v({9, 7, 5}, ScalarType::int16);
  std::uint32_t h = 12345;
  for (int k = 0; k < 5; ++k)
    for (int j = 0; j < 7; ++j)
      for (int i = 0; i < 9; ++i) {
        h = h * 1664525u + 1013904223u;
        v.set_value(i, j, k, double(int(h >> 20) - 2048));
      }
  v.update_range();
  const GradientTable table(v, GradientFormat::exact);
  for (int k = 0; k < 5; ++k)
    for (int j = 0; j < 7; ++j)
      for (int i = 0; i < 9; ++i) {
        const Vec3 want = voxel_gradient(v, i, j, k);
        const Vec3f got = table.at(i, j, k);
        EXPECT_NEAR(got.x, want.x, 0.51 * table.scale()) << i << "," << j << "," << k;
        EXPECT_NEAR(got.y, want.y, 0.51 * table.scale()) << i << "," << j << "," << k;
        EXPECT_NEAR(got.z, want.z, 0.51 * table.scale()) << i << "," << j << "," << k;
      }
  const GridView<std::int16_t> grid(v);
  for (Vec3f p : {Vec3f{0.3f, 0.2f, 0.1f}, Vec3f{-0.4f, 6.4f, 4.3f}, Vec3f{8.4f, 3.5f, 2.0f}, Vec3f{4.5f, 3.3f, 2.2f}}) {
    const Vec3f a = table.trilinear(p), b = gradient_central<std::int16_t, Filter::trilinear>(grid, p);
    EXPECT_NEAR(a.x, b.x, 2 * table.scale());
    EXPECT_NEAR(a.y, b.y, 2 * table.scale());
    EXPECT_NEAR(a.z, b.z, 2 * table.scale());
  }
}

TEST(DasIso, SphereHitWithinAHundredthOfAVoxel) {
  const int n = 128;
  const double radius = 56;
  const Volume v = make_sphere_distance(n, radius);
  const PreparedVolume prepared = PreparedVolume::borrow(v);  // one gradient table for every D2
  const TransferFunction tf({{-1, {1, 1, 1, 1}}, {1, {1, 1, 1, 1}}});
  for (float d2 : {1.0f, 2.0f, 4.0f}) {
    RenderParams p;
    p.width = p.height = 96;
    p.camera.orthographic = true;
    p.mode = RenderMode::das_iso;
    p.isovalue = 0;
    p.das.d2 = d2;
    p.das.epsilon = 0.001f;
    const RenderResult r = render(prepared, tf, p);
    const test::DepthError e = test::centred_sphere_depth_error(r, p, v, radius);
    EXPECT_GT(e.checked, 1000);
    EXPECT_LT(e.worst, 0.01) << "D2 = " << d2;
    EXPECT_GT(r.stats.bisection_iterations, 0);
  }
}

// DAS against the fine fixed-step reference (step 0.1), on both phantoms: a quality floor, and
// well under half of fixed step 0.5's samples with neither skipping empty space: the paper's
// comparison (eq. 7-9 against ordinary fixed-step casting; 0.28x and 0.45x here). With skipping
// on both sides DAS no longer wins on the Shepp-Logan (1.2x this view's samples), because fixed
// skipping walks 4³ octants inside occupied cells (issue 12, round 7) and DAS's steps cannot.
struct Phantom {
  const char* name;
  Volume volume;
  TransferFunction tf;
  double isovalue;
};

TEST(Das, MatchesTheFineReferenceWithFewerSamples) {
  std::vector<Phantom> phantoms;
  {
    Volume sl = make_shepp_logan(128);
    TransferFunction bone = make_preset("ct-bone", sl);
    phantoms.push_back({"shepp-logan", std::move(sl), bone, 150});
  }
  phantoms.push_back({"marschner-lobb", make_marschner_lobb(64),
                      TransferFunction({{0.40, {0.9f, 0.9f, 0.9f, 0.0f}},
                                        {0.50, {0.9f, 0.7f, 0.4f, 0.35f}},
                                        {0.70, {1.0f, 1.0f, 1.0f, 0.8f}}}),
                      0.40});
  for (const Phantom& ph : phantoms) {
    RenderParams p;
    p.width = p.height = 160;
    p.camera.azimuth_deg = 30;
    p.camera.elevation_deg = 20;
    p.step_voxels = 0.1;
    const RenderResult reference = render(ph.volume, ph.tf, p);
    p.step_voxels = 0.5;
    p.empty_space_skipping = false;
    const RenderResult fixed = render(ph.volume, ph.tf, p);
    p.mode = RenderMode::das;
    p.isovalue = ph.isovalue;
    const RenderResult das = render(ph.volume, ph.tf, p);
    const double psnr = test::psnr_rgb8(das.image, reference.image);
    const double ratio = das.stats.samples_per_ray() / fixed.stats.samples_per_ray();
    std::printf("%s: DAS PSNR %.2f dB vs fixed-0.1 (fixed-0.5: %.2f dB); samples/ray DAS %.1f, fixed-0.5 %.1f (ratio %.2f)\n",
                ph.name, psnr, test::psnr_rgb8(fixed.image, reference.image), das.stats.samples_per_ray(),
                fixed.stats.samples_per_ray(), ratio);
    RecordProperty(std::string(ph.name) + "_das_psnr", std::to_string(psnr));
    RecordProperty(std::string(ph.name) + "_sample_ratio", std::to_string(ratio));
    EXPECT_GE(psnr, 35.0) << ph.name;
    EXPECT_LT(ratio, 0.6) << ph.name;
  }
}

TEST(Das, EarlyTerminationStopsEveryRayAtAnOpaqueSlab) {
  const Volume v = make_box({32, 32, 32}, {0, 8, 0}, {31, 31, 31});
  RenderParams p;
  p.width = p.height = 32;
  p.camera.orthographic = true;
  p.mode = RenderMode::das;
  p.isovalue = 0.5;
  p.jitter = false;
  const TransferFunction tf({{0.5, {1, 1, 1, 0}}, {1.0, {1, 1, 1, 1}}});
  const RenderResult r = render(v, tf, p);
  EXPECT_EQ(r.stats.terminated_early, r.stats.rays);
  // Air in front of the slab is 8.5 voxels; D2 = 2 steps reach it in a handful of samples,
  // and no ray continues through the 24 voxels behind the face.
  EXPECT_LT(r.stats.samples_per_ray(), 16.0);
  EXPECT_GT(r.image.at(16, 16, 3), 0.99f);
}
