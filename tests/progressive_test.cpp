// Progressive rendering: the reduced frame is the full frame at lower resolution, and the
// governor picks the divisor that fits its budget.
#include <gtest/gtest.h>

#include <cstring>

#include "dasray/phantom.h"
#include "dasray/progressive.h"
#include "render_test_support.h"

using namespace dasray;

TEST(Progressive, UpscaleOfAConstantImageIsConstantAndKeepsSize) {
  ImageF small{3, 2, 4, std::vector<float>(3 * 2 * 4, 0.25f)};
  const ImageF big = upscale_bilinear(small, 13, 7);
  ASSERT_EQ(big.width, 13);
  ASSERT_EQ(big.height, 7);
  for (float v : big.pixels) EXPECT_FLOAT_EQ(v, 0.25f);
}

TEST(Progressive, UpscaleInterpolatesBetweenPixelCentres) {
  ImageF small{2, 1, 1, {0.0f, 1.0f}};
  const ImageF big = upscale_bilinear(small, 4, 1);  // centres at 0.25, 0.75 of a source pixel
  EXPECT_FLOAT_EQ(big.at(0, 0, 0), 0.0f);   // clamped left of the first centre
  EXPECT_FLOAT_EQ(big.at(1, 0, 0), 0.25f);
  EXPECT_FLOAT_EQ(big.at(2, 0, 0), 0.75f);
  EXPECT_FLOAT_EQ(big.at(3, 0, 0), 1.0f);
}

TEST(Progressive, DivisorOneIsTheFullRenderAndTwoStaysClose) {
  const Volume v = make_shepp_logan(64);
  const TransferFunction tf = make_preset("ct-soft", v);
  RenderParams p;
  p.width = p.height = 128;
  const RenderResult full = render(v, tf, p);
  const RenderResult same = render_at_divisor(v, tf, p, 1);
  EXPECT_EQ(std::memcmp(full.image.pixels.data(), same.image.pixels.data(), full.image.pixels.size() * 4), 0);
  const RenderResult half = render_at_divisor(v, tf, p, 2);
  EXPECT_EQ(half.image.width, 128);
  EXPECT_EQ(half.stats.pixels, 64 * 64);
  EXPECT_GT(test::psnr_rgb8(full.image, half.image), 22.0);  // a blurred, not a wrong, picture
  EXPECT_THROW(render_at_divisor(v, tf, p, 0), Error);
}

TEST(Progressive, GovernorPicksTheSmallestDivisorThatFitsTheBudget) {
  ResolutionGovernor g(30.0, 8);
  EXPECT_EQ(g.divisor(), 2);
  g.record(20.0);  // 20 ms at 1/2 -> 80 ms at full: 1/2 (20 ms) fits, 1/1 does not
  EXPECT_EQ(g.divisor(), 2);
  g.record(6.0);   // 24 ms at full
  EXPECT_EQ(g.divisor(), 1);
  g.record(250.0);  // 250 ms at full -> 1/3 gives 27.8 ms
  EXPECT_EQ(g.divisor(), 3);
  g.record(1e6);
  EXPECT_EQ(g.divisor(), 8);
}

// One rounding for every caller (render_at_divisor and the viewer's moving frames): up, so the
// reduced frame times the divisor covers the full one.
TEST(Progressive, ReducedSideRoundsUp) {
  EXPECT_EQ(reduced_side(128, 2), 64);
  EXPECT_EQ(reduced_side(129, 2), 65);
  EXPECT_EQ(reduced_side(100, 3), 34);
  EXPECT_EQ(reduced_side(1, 8), 1);
  EXPECT_EQ(reduced_side(16, 16), 1);
  const Volume v = make_shepp_logan(32);
  RenderParams p;
  p.width = 33;
  p.height = 20;
  const RenderResult r = render_at_divisor(v, make_preset("ct-soft", v), p, 4);
  EXPECT_EQ(r.stats.pixels, 9 * 5);
  EXPECT_EQ(r.image.width, 33);
}
