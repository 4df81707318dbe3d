// Gradient-magnitude opacity: 0 everywhere renders nothing, 1 everywhere renders today's image
// exactly, a factor scales opacity as a TF with scaled opacities would, and magnitudes are
// in data units per mm.
#include <gtest/gtest.h>

#include <fstream>

#include "dasray/names.h"
#include "dasray/phantom.h"
#include "dasray/render.h"
#include "dasray/transfer_function.h"
#include "test_support.h"

namespace dasray {
namespace {

TransferFunction bone() { return make_preset("ct-bone", Volume{}); }

RenderParams view() {
  RenderParams p;
  p.width = p.height = 96;
  p.camera.azimuth_deg = 30;
  p.camera.elevation_deg = 20;
  return p;
}

TEST(GradientOpacity, ZeroEverywhereRendersNothing) {
  const Volume v = make_phantom("shepp-logan", 64);
  TransferFunction tf = bone();
  tf.set_gradient_opacity({{0, 0.0f}});
  const RenderResult r = render(v, tf, view());
  for (float x : r.image.pixels) ASSERT_EQ(x, 0.0f);
}

TEST(GradientOpacity, OneEverywhereRendersTodaysImageExactly) {
  const Volume v = make_phantom("shepp-logan", 64);
  const RenderResult today = render(v, bone(), view());
  // A constant 1 (Slicer's usual "4 0 1 255 1") is no gradient opacity at all.
  TransferFunction one = bone();
  one.set_gradient_opacity({{0, 1.0f}, {255, 1.0f}});
  EXPECT_FALSE(one.has_gradient_opacity());
  EXPECT_EQ(render(v, one, view()).image.pixels, today.image.pixels);
  // 1 over every gradient the phantom has, but not constant: the gradient-opacity loop runs,
  // with skipping, jitter, shading and early termination, and must give the same image.
  TransferFunction ones = bone();
  ones.set_gradient_opacity({{0, 1.0f}, {1e7, 1.0f}, {2e7, 0.0f}});
  ASSERT_TRUE(ones.has_gradient_opacity());
  for (bool skip : {true, false}) {
    RenderParams p = view();
    p.empty_space_skipping = skip;
    EXPECT_EQ(render(v, ones, p).image.pixels, render(v, bone(), p).image.pixels) << "skipping " << skip;
  }
  RenderParams weighted = view();
  weighted.distance.fn = DistanceFunction::f1;
  EXPECT_EQ(render(v, ones, weighted).image.pixels, render(v, bone(), weighted).image.pixels);
}

// v = 10 i with 2 mm voxels along x: |grad| = 5 per mm inside.
Volume ramp() {
  Volume v({24, 24, 24}, ScalarType::float32, {2, 1, 1}, {0, 0, 0});
  for (int k = 0; k < 24; ++k)
    for (int j = 0; j < 24; ++j)
      for (int i = 0; i < 24; ++i) v.set_value(i, j, k, 10.0 * i);
  v.update_range();
  return v;
}

TransferFunction flat(float opacity) {
  return TransferFunction({{-10, {1, 1, 1, opacity}}, {400, {1, 1, 1, opacity}}}, "flat");
}

// On the ramp (|grad| 5 per mm inside), a gradient opacity of 0 at 0 and 1 at 10 per mm halves
// every sample's opacity: the image of the TF of half the opacity. Returns the halved render.
RenderResult expect_half_opacity(RenderMode mode) {
  const Volume v = ramp();
  RenderParams p = view();
  p.mode = mode;
  p.shading.enabled = false;
  p.crop = CropBox{2, 21, 0, 23, 0, 23};  // away from the faces, where differences are one-sided
  TransferFunction half = flat(0.05f);
  half.set_gradient_opacity({{0, 0.0f}, {10, 1.0f}});
  const RenderResult a = render(v, half, p);
  const RenderResult b = render(v, flat(0.025f), p);
  double worst = 0, lit = 0;
  for (std::size_t i = 0; i < a.image.pixels.size(); ++i) {
    worst = std::max(worst, double(std::fabs(a.image.pixels[i] - b.image.pixels[i])));
    lit += b.image.pixels[i] > 0.05f;
  }
  EXPECT_LT(worst, 2e-4) << render_mode_name(mode);
  EXPECT_GT(lit, 1000) << render_mode_name(mode);
  return a;
}

TEST(GradientOpacity, ScalesOpacityByTheFactorOfTheGradientMagnitudePerMm) {
  const RenderResult a = expect_half_opacity(RenderMode::fixed);
  const Volume v = ramp();
  RenderParams p = view();
  p.shading.enabled = false;
  p.crop = CropBox{2, 21, 0, 23, 0, 23};
  // Were the magnitude per voxel (10) instead of per mm (5), the factor would be 1.
  const RenderResult full = render(v, flat(0.05f), p);
  double gap = 0;
  for (std::size_t i = 0; i < a.image.pixels.size(); ++i)
    gap = std::max(gap, double(std::fabs(full.image.pixels[i] - a.image.pixels[i])));
  EXPECT_GT(gap, 0.05);
}

TEST(GradientOpacity, TransferFunctionJsonCarriesIt) {
  const auto dir = test::temp_dir();
  const auto good = dir / "g.json", bad = dir / "b.json";
  std::ofstream(good) << R"({"points": [{"value": 0, "color": [1,1,1], "opacity": 0.5}],
                             "gradient_opacity": [{"magnitude": 0, "opacity": 0}, {"magnitude": 100, "opacity": 1}]})";
  std::ofstream(bad) << R"({"points": [{"value": 0, "color": [1,1,1], "opacity": 0.5}],
                            "gradient_opacity": [{"magnitude": 100, "opacity": 1}, {"magnitude": 0, "opacity": 0}]})";
  const TransferFunction tf = load_transfer_function(good);
  ASSERT_EQ(tf.gradient_opacity().size(), 2u);
  EXPECT_FLOAT_EQ(tf.gradient_factor(25), 0.25f);
  EXPECT_THROW(load_transfer_function(bad), Error);
  // The bounded DAS rule does not apply it yet, and says so.
  RenderParams p = view();
  p.mode = RenderMode::das;
  p.das.rule = DasRule::bounded;
  EXPECT_THROW(render(make_phantom("shepp-logan", 32), tf, p), Error);
}

// DAS (the paper's rule) applies it to each piece, from the gradient at the piece's shading
// point, and decides early termination from the scaled optical depth.
TEST(GradientOpacity, DasZeroRendersNothingAndOneRendersTodaysImage) {
  const Volume v = make_phantom("shepp-logan", 64);
  RenderParams p = view();
  p.mode = RenderMode::das;
  TransferFunction zero = bone();
  zero.set_gradient_opacity({{0, 0.0f}});
  for (float x : render(v, zero, p).image.pixels) ASSERT_EQ(x, 0.0f);
  TransferFunction ones = bone();
  ones.set_gradient_opacity({{0, 1.0f}, {1e7, 1.0f}, {2e7, 0.0f}});
  for (bool skip : {true, false}) {
    p.empty_space_skipping = skip;
    EXPECT_EQ(render(v, ones, p).image.pixels, render(v, bone(), p).image.pixels) << "skipping " << skip;
  }
  p.distance.fn = DistanceFunction::f2;
  EXPECT_EQ(render(v, ones, p).image.pixels, render(v, bone(), p).image.pixels);
  // das-iso draws the surface: the gradient opacity changes nothing there.
  p.mode = RenderMode::das_iso;
  EXPECT_EQ(render(v, zero, p).image.pixels, render(v, bone(), p).image.pixels);
}

TEST(GradientOpacity, DasScalesOpacityAsFixedStepDoes) {
  // Piece by piece, whatever DAS's steps are.
  expect_half_opacity(RenderMode::das);
}

}  // namespace
}  // namespace dasray
