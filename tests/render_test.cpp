// The fixed-step baseline against analytic answers: Beer–Lambert, a sphere's hit depth,
// Marschner–Lobb convergence, and determinism across thread counts.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "dasray/phantom.h"
#include "dasray/render.h"
#include "render_test_support.h"

using namespace dasray;

namespace {

RenderParams orthographic_params(int size) {
  RenderParams p;
  p.width = p.height = size;
  p.camera.orthographic = true;
  p.shading.enabled = false;
  p.early_termination = false;
  return p;
}

TransferFunction constant_tf(double value, float opacity) {
  return TransferFunction({{value - 1, {1, 1, 1, opacity}}, {value + 1, {1, 1, 1, opacity}}});
}

}  // namespace

// A constant medium of per-voxel opacity a over L voxels must give 1 - (1 - a)^L = 1 - exp(-sigma L)
// whatever the step, including the final partial step and with jitter on.
TEST(FixedStep, ConstantMediumMatchesBeerLambert) {
  const Volume v = make_constant({32, 32, 32}, 5.0);
  const float a = 0.02f;
  const double expected = 1.0 - std::pow(1.0 - a, 32.0);
  for (double step : {0.25, 0.3, 0.5, 0.7, 1.0, 1.5, 2.0}) {
    for (bool jitter : {false, true}) {
      RenderParams p = orthographic_params(33);
      p.step_voxels = step;
      p.jitter = jitter;
      const RenderResult r = render(v, constant_tf(5.0, a), p);
      // The central pixel looks straight down y through the 32-voxel box.
      EXPECT_NEAR(r.image.at(16, 16, 3), expected, 1e-3) << "step " << step << " jitter " << jitter;
    }
  }
}

TEST(FixedStep, AnisotropicSpacingCountsMillimetres) {
  // 16 voxels of 2 mm along y = 32 mm = 32 "voxels" of the smallest (1 mm) spacing.
  Volume v = make_constant({16, 16, 16}, 5.0);
  v.set_spacing_mm({1, 2, 1});
  RenderParams p = orthographic_params(33);
  p.step_voxels = 0.5;
  const RenderResult r = render(v, constant_tf(5.0, 0.02f), p);
  EXPECT_NEAR(r.image.at(16, 16, 3), 1.0 - std::pow(0.98, 32.0), 1e-3);
}

TEST(FirstHitIso, SphereDepthMatchesTheAnalyticDepth) {
  const int n = 72;
  const double radius = 30;
  const Volume v = make_sphere_distance(n, radius);
  RenderParams p = orthographic_params(128);
  p.mode = RenderMode::iso;
  p.isovalue = 0.0;
  p.step_voxels = 0.5;
  const TransferFunction tf({{-1, {1, 1, 1, 1}}, {1, {1, 1, 1, 1}}});
  const RenderResult r = render(v, tf, p);
  const test::DepthError e = test::centred_sphere_depth_error(r, p, v, radius);
  EXPECT_GT(e.checked, 1000);
  EXPECT_LT(e.worst, 0.02) << "worst depth error in voxels";
}

TEST(FixedStep, MarschnerLobbConvergesWithResolution) {
  const TransferFunction tf({{0.30, {0.9f, 0.9f, 0.9f, 0.0f}},
                             {0.50, {0.9f, 0.7f, 0.4f, 0.35f}},
                             {0.70, {1.0f, 1.0f, 1.0f, 0.8f}}});
  const WorldField analytic = [](Vec3 p) { return marschner_lobb(p.x, p.y, p.z); };
  std::vector<double> psnrs;
  for (int n : {41, 64, 128}) {
    const Volume sampled = make_marschner_lobb(n);
    RenderParams p;
    p.width = p.height = 96;
    p.step_voxels = 0.05;
    p.camera.elevation_deg = 30;
    p.camera.azimuth_deg = 20;
    const ImageF a = render(sampled, tf, p).image;
    const ImageF b = render_analytic(sampled, analytic, tf, p).image;
    psnrs.push_back(test::psnr_rgb8(a, b));
  }
  RecordProperty("psnr_41", std::to_string(psnrs[0]));
  RecordProperty("psnr_64", std::to_string(psnrs[1]));
  RecordProperty("psnr_128", std::to_string(psnrs[2]));
  std::printf("Marschner-Lobb PSNR vs analytic: 41^3 %.2f dB, 64^3 %.2f dB, 128^3 %.2f dB\n", psnrs[0], psnrs[1],
              psnrs[2]);
  EXPECT_LT(psnrs[0], psnrs[1]);
  EXPECT_LT(psnrs[1], psnrs[2]);
  EXPECT_GE(psnrs[2], 30.0);
}

TEST(Render, ImageIsBitIdenticalForAnyThreadCount) {
  const Volume v = make_shepp_logan(64);
  const TransferFunction tf = make_preset("ct-bone", v);
  for (RenderMode mode : {RenderMode::fixed, RenderMode::mip, RenderMode::iso}) {
    RenderParams p;
    p.width = p.height = 80;
    p.mode = mode;
    p.threads = 1;
    const RenderResult one = render(v, tf, p);
    p.threads = 2;
    const RenderResult two = render(v, tf, p);
    ASSERT_EQ(one.image.pixels.size(), two.image.pixels.size());
    EXPECT_EQ(0, std::memcmp(one.image.pixels.data(), two.image.pixels.data(), one.image.pixels.size() * 4));
    EXPECT_EQ(one.stats.samples, two.stats.samples);
  }
}

TEST(FixedStep, EarlyTerminationStopsAtAnOpaqueSlab) {
  // An opaque slab filling y >= 8 of a 32^3 box: rays along +y stop a step or so past its face.
  const Volume v = make_box({32, 32, 32}, {0, 8, 0}, {31, 31, 31});
  RenderParams p = orthographic_params(32);
  p.early_termination = true;
  p.jitter = false;
  p.step_voxels = 0.5;
  const TransferFunction tf({{0.5, {1, 1, 1, 0}}, {1.0, {1, 1, 1, 1}}});
  const RenderResult r = render(v, tf, p);
  EXPECT_EQ(r.stats.terminated_early, r.stats.rays);
  // Without termination each ray takes 64 samples; with it at most the chunk that reached the slab.
  EXPECT_LT(r.stats.samples_per_ray(), 64.0);
  EXPECT_GT(r.image.at(16, 16, 3), 0.99f);
}

TEST(Mip, ReturnsTheWindowedMaximum) {
  Volume v = make_constant({16, 16, 16}, 0.0);
  v.set_value(8, 8, 8, 10.0);
  v.update_range();
  RenderParams p = orthographic_params(31);
  p.mode = RenderMode::mip;
  p.filter = Filter::nearest;
  const TransferFunction tf({{0, {1, 1, 1, 0}}, {10, {1, 1, 1, 1}}});
  const RenderResult r = render(v, tf, p);
  // Pixel (15, 15) looks through voxel (8, *, 8)'s neighbourhood; nearest sampling sees the 10.
  float brightest = 0;
  for (int y = 0; y < 31; ++y)
    for (int x = 0; x < 31; ++x) brightest = std::max(brightest, r.image.at(x, y, 0));
  EXPECT_FLOAT_EQ(brightest, 1.0f);
  EXPECT_FLOAT_EQ(r.image.at(2, 2, 0), 0.0f);
}

TEST(Render, RejectsBadParameters) {
  const Volume v = make_constant({4, 4, 4}, 1.0);
  RenderParams p;
  p.step_voxels = 0;
  EXPECT_THROW(render(v, constant_tf(1, 0.1f), p), Error);
  p = {};
  p.width = -3;
  EXPECT_THROW(render(v, constant_tf(1, 0.1f), p), Error);
}

TEST(FixedStep, StepDistanceFunctionCutsOpacityAtK) {
  // Weight 1 before k, 0 after: only the first k * diagonal mm of the medium count.
  const Volume v = make_constant({32, 32, 32}, 5.0);
  RenderParams p = orthographic_params(33);
  p.step_voxels = 0.05;
  p.jitter = false;
  p.distance = {DistanceFunction::step, 0.25, 1.0, 0.0};
  const RenderResult r = render(v, constant_tf(5.0, 0.02f), p);
  const double cutoff_voxels = 0.25 * 32 * std::sqrt(3.0);  // k times the box diagonal
  EXPECT_NEAR(r.image.at(16, 16, 3), 1.0 - std::pow(0.98, cutoff_voxels), 2e-3);
}

TEST(Render, EnhanceUsesTheFuzzyThresholdAsIsovalue) {
  // Two materials, 100 and 900: the automatic threshold must fall between them.
  Volume v = make_constant({24, 24, 24}, 100.0);
  for (int k = 8; k < 16; ++k)
    for (int j = 8; j < 16; ++j)
      for (int i = 8; i < 16; ++i) v.set_value(i, j, k, 900.0);
  v.update_range();
  RenderParams p;
  p.width = p.height = 16;
  p.mode = RenderMode::das_iso;
  p.enhance = true;
  const RenderResult r = render(v, constant_tf(500, 0.5f), p);
  EXPECT_GT(r.stats.isovalue, 100.0);
  EXPECT_LT(r.stats.isovalue, 900.0);
  EXPECT_GT(r.image.at(8, 8, 3), 0.99f);  // the cube is found
}

// Rays and shading assume orthonormal direction cosines; a library caller that sets a sheared
// or scaled matrix gets a one-line "unsupported" error, while a rotation renders as usual.
TEST(FixedStep, ANonOrthonormalDirectionIsRefusedAndARotationIsNot) {
  Volume v = make_constant({8, 8, 8}, 5.0);
  const RenderParams p = orthographic_params(9);
  const TransferFunction tf = constant_tf(5.0, 0.1f);
  const double c = std::cos(0.3), s = std::sin(0.3);
  v.set_direction(Mat3::from_columns({c, s, 0}, {-s, c, 0}, {0, 0, 1}));
  EXPECT_NO_THROW(render(v, tf, p));
  for (const Mat3& bad : {Mat3::from_columns({1, 0, 0}, {0.2, 1, 0}, {0, 0, 1}),    // sheared
                          Mat3::from_columns({2, 0, 0}, {0, 1, 0}, {0, 0, 1})}) {   // scaled
    v.set_direction(bad);
    try {
      render(v, tf, p);
      ADD_FAILURE() << "a non-orthonormal direction rendered";
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::unsupported);
      EXPECT_NE(std::string(e.what()).find("orthonormal"), std::string::npos) << e.what();
    }
  }
}

// The pre-integrated fixed march (--preintegrate) on a constant medium: every segment is
// constant-valued, so its opacity must be the plain march's, and the total Beer–Lambert's.
TEST(FixedStep, PreintegratedConstantMediumMatchesBeerLambert) {
  const Volume v = make_constant({32, 32, 32}, 5.0);
  const float a = 0.02f;
  const double expected = 1.0 - std::pow(1.0 - a, 32.0);
  for (double step : {0.5, 1.0, 2.0}) {
    for (bool jitter : {false, true}) {
      RenderParams p = orthographic_params(33);
      p.step_voxels = step;
      p.jitter = jitter;
      p.preintegrate = true;
      const RenderResult r = render(v, constant_tf(5.0, a), p);
      EXPECT_NEAR(r.image.at(16, 16, 3), expected, 1e-3) << "step " << step << " jitter " << jitter;
      EXPECT_GT(r.stats.samples, 0);
    }
  }
}
