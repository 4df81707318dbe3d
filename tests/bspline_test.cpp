// Tricubic B-spline reconstruction (--filter cubic): the prefiltered spline passes through every
// voxel, reproduces a linear ramp away from the faces, shades from its central difference, skipping
// stays exact, and on a thick-slice Marschner-Lobb it beats trilinear (smooth_gradients_test).
#include <gtest/gtest.h>

#include <cmath>

#include "dasray/bspline.h"
#include "dasray/names.h"
#include "dasray/phantom.h"
#include "dasray/render.h"
#include "dasray/transfer_function.h"

namespace dasray {
namespace {

Volume noise_volume(Dims d) {
  Volume v(d, ScalarType::int16, {1, 1, 1}, {0, 0, 0});
  std::uint32_t s = 12345;
  for (std::int64_t k = 0; k < d.z; ++k)
    for (std::int64_t j = 0; j < d.y; ++j)
      for (std::int64_t i = 0; i < d.x; ++i) {
        s = s * 1664525u + 1013904223u;
        v.set_value(i, j, k, double((s >> 16) % 2000) - 1000.0);
      }
  v.update_range();
  return v;
}

TEST(Bspline, PassesThroughEveryVoxel) {
  for (Dims d : {Dims{9, 7, 5}, Dims{2, 3, 1}, Dims{1, 6, 4}}) {
    const Volume v = noise_volume(d);
    const Volume c = bspline_coefficients(v);
    const GridView<float> grid(c);
    double worst = 0;
    for (std::int64_t k = 0; k < d.z; ++k)
      for (std::int64_t j = 0; j < d.y; ++j)
        for (std::int64_t i = 0; i < d.x; ++i)
          worst = std::max(worst, std::fabs(sample_bspline(grid, {float(i), float(j), float(k)}) - v.value_at(i, j, k)));
    EXPECT_LT(worst, 2e-3) << d.x << "x" << d.y << "x" << d.z;  // of values up to 1000
  }
}

TEST(Bspline, ReproducesARampInsideAndItsSlope) {
  const Volume ramp = make_ramp({32, 16, 16}, 0, {1, 0, 0});  // v = i
  const Volume c = bspline_coefficients(ramp);
  const GridView<float> grid(c);
  for (float x = 8.0f; x <= 23.0f; x += 0.37f) {
    const Vec3f p{x, 7.3f, 8.6f};
    EXPECT_NEAR(sample_bspline(grid, p), x, 1e-3) << x;
    const Vec3f g = gradient_bspline_central(grid, p);
    EXPECT_NEAR(g.x, 1.0f, 1e-3);
    EXPECT_NEAR(g.y, 0.0f, 1e-3);
    EXPECT_NEAR(g.z, 0.0f, 1e-3);
  }
}

TEST(Bspline, GradientIsTheCentralDifferenceOfTheSpline) {
  const Volume v = noise_volume({10, 9, 8});
  const Volume c = bspline_coefficients(v);
  const GridView<float> grid(c);
  for (Vec3f p : {Vec3f{3.3f, 4.7f, 2.2f}, Vec3f{5.5f, 1.25f, 6.9f}, Vec3f{0.0f, 8.0f, 7.0f}}) {
    const Vec3f g = gradient_bspline_central(grid, p);
    const auto at = [&](float x, float y, float z) { return sample_bspline(grid, {x, y, z}); };
    EXPECT_FLOAT_EQ(g.x, 0.5f * (at(p.x + 1, p.y, p.z) - at(p.x - 1, p.y, p.z)));
    EXPECT_FLOAT_EQ(g.y, 0.5f * (at(p.x, p.y + 1, p.z) - at(p.x, p.y - 1, p.z)));
    EXPECT_FLOAT_EQ(g.z, 0.5f * (at(p.x, p.y, p.z + 1) - at(p.x, p.y, p.z - 1)));
  }
}

TEST(Bspline, RendersAndSkippingStaysExact) {
  const Volume v = make_phantom("shepp-logan", 48);
  const TransferFunction tf = make_preset("ct-bone", v);
  for (RenderMode mode : {RenderMode::fixed, RenderMode::iso, RenderMode::das, RenderMode::mip}) {
    RenderParams p;
    p.width = p.height = 64;
    p.mode = mode;
    p.filter = Filter::cubic;
    p.camera.azimuth_deg = 25;
    const RenderResult skipped = render(v, tf, p);
    p.empty_space_skipping = false;
    const RenderResult dense = render(v, tf, p);
    if (mode != RenderMode::das) {  // braces: EXPECT_EQ expands to an if/else of its own
      EXPECT_EQ(skipped.image.pixels, dense.image.pixels) << render_mode_name(mode);
    }
    double lit = 0;
    for (std::size_t i = 3; i < dense.image.pixels.size(); i += 4) lit += dense.image.pixels[i] > 0.1f;
    EXPECT_GT(lit, 200) << render_mode_name(mode);
  }
}

TEST(Bspline, RefusedWhereItDoesNotApply) {
  const Volume v = make_phantom("shepp-logan", 16);
  RenderParams p;
  p.width = p.height = 8;
  p.mode = RenderMode::das;
  p.das.step_gradient = Filter::cubic;
  EXPECT_THROW(render(v, make_preset("ct-bone", v), p), Error);
}

}  // namespace
}  // namespace dasray
