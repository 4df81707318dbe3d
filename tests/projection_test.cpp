// MinIP, AIP and additive against their analytic values on a ramp, a box phantom and a uniform volume.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "dasray/render.h"
#include "dasray/transfer_function.h"

namespace dasray {
namespace {

Volume make(const std::function<double(int, int, int)>& f) {
  Volume v({32, 32, 32}, ScalarType::int16, {1, 1, 1}, {0, 0, 0});
  for (int k = 0; k < 32; ++k)
    for (int j = 0; j < 32; ++j)
      for (int i = 0; i < 32; ++i) v.set_value(i, j, k, f(i, j, k));
  v.update_range();
  return v;
}

// Anterior orthographic view: every ray runs along +P (the j axis) through the whole box.
RenderParams params(RenderMode mode) {
  RenderParams p;
  p.mode = mode;
  p.width = p.height = 64;
  p.camera.orthographic = true;
  p.jitter = false;
  p.step_voxels = 0.25;
  return p;
}

// The grey of the centre 5x5 pixels, each checked against `want` (intensity in [0, 1]).
void expect_centre(const RenderResult& r, double want, double tolerance, const char* what) {
  for (int y = 30; y < 35; ++y)
    for (int x = 30; x < 35; ++x) {
      EXPECT_NEAR(r.image.at(x, y, 0), want, tolerance) << what << " at " << x << "," << y;
      EXPECT_EQ(r.image.at(x, y, 0), r.image.at(x, y, 3)) << what << ": grey, premultiplied like MIP";
    }
}

TEST(Projection, RampAlongTheRayGivesItsMeanMinimumAndMaximum) {
  const Volume v = make([](int, int j, int) { return 10.0 * j; });  // 0..310 along the ray
  const TransferFunction window = make_window(155, 310);             // grey = v / 310
  // Over the box [-0.5, 31.5] the clamped ramp is symmetric about 15.5: its mean is 155.
  expect_centre(render(v, window, params(RenderMode::aip)), 0.5, 1e-4, "aip");
  expect_centre(render(v, window, params(RenderMode::minip)), 0.0, 1e-6, "minip");
  expect_centre(render(v, window, params(RenderMode::mip)), 1.0, 1e-6, "mip");
}

TEST(Projection, BoxPhantomAverageIsItsLengthFractionAndMinipSeesTheBackground) {
  // A 12-voxel-deep box of 1000 (j = 8..19) in 32 voxels of 0: the trilinear field's
  // integral across each edge cell is that of a sharp edge, so AIP = 1000 * 12 / 32.
  const Volume v = make([](int i, int j, int k) {
    return (i >= 10 && i <= 21 && k >= 10 && k <= 21 && j >= 8 && j <= 19) ? 1000.0 : 0.0;
  });
  const TransferFunction window = make_window(500, 1000);  // grey = v / 1000
  expect_centre(render(v, window, params(RenderMode::aip)), 12.0 / 32.0, 1e-3, "aip");
  expect_centre(render(v, window, params(RenderMode::minip)), 0.0, 1e-6, "minip");
  // Cropped to the box's inside (voxels 9..18: the box [8.5, 18.5], where the trilinear field
  // is 1000 throughout), both see only the box.
  RenderParams cropped = params(RenderMode::minip);
  cropped.crop = CropBox{0, 31, 9, 18, 0, 31};
  expect_centre(render(v, window, cropped), 1.0, 1e-6, "cropped minip");
  cropped.mode = RenderMode::aip;
  expect_centre(render(v, window, cropped), 1.0, 1e-6, "cropped aip");
}

TEST(Projection, AipOfAUniformVolumeIsItsValueFromAnyView) {
  const Volume v = make([](int, int, int) { return 700.0; });
  const TransferFunction window = make_window(500, 1000);
  RenderParams p = params(RenderMode::aip);
  p.camera.orthographic = false;
  p.camera.azimuth_deg = 33;
  p.camera.elevation_deg = 21;
  p.jitter = true;
  const RenderResult r = render(v, window, p);
  int hit = 0;
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x)
      if (r.image.at(x, y, 3) > 0) {
        ++hit;
        ASSERT_NEAR(r.image.at(x, y, 0), 0.7, 1e-5) << x << "," << y;
      }
  EXPECT_GT(hit, 1000);
  p.mode = RenderMode::minip;
  expect_centre(render(v, window, p), 0.7, 1e-6, "minip");
}

// A TF of constant opacity `a` (per voxel length) over the window [0, hi]: grey = v / hi. The
// sum takes its extinction per voxel, sigma = -ln(1 - a).
double sigma(double a) { return -std::log(1.0 - a); }

TransferFunction constant_opacity(double hi, float a) {
  return TransferFunction({{0, {1, 1, 1, a}}, {hi, {1, 1, 1, a}}}, "flat");
}

TEST(Projection, AdditiveSumsOpacityTimesWindowedValuePerVoxel) {
  // Uniform 700 over the window [0, 1000]: each voxel length adds sigma * 0.7, and the anterior
  // ray crosses the whole box, 32 voxels: sigma(0.01) * 0.7 * 32 = 0.2251.
  const Volume uniform = make([](int, int, int) { return 700.0; });
  expect_centre(render(uniform, constant_opacity(1000, 0.01f), params(RenderMode::additive)), sigma(0.01) * 0.7 * 32, 1e-4, "uniform");
  // The sum does not depend on the step.
  RenderParams coarse = params(RenderMode::additive);
  coarse.step_voxels = 1.0;
  expect_centre(render(uniform, constant_opacity(1000, 0.01f), coarse), sigma(0.01) * 0.7 * 32, 1e-4, "uniform, step 1");
  // The ramp of the first test: its windowed mean is 0.5, so sigma(0.02) * 0.5 * 32.
  const Volume ramp = make([](int, int j, int) { return 10.0 * j; });
  expect_centre(render(ramp, constant_opacity(310, 0.02f), params(RenderMode::additive)), sigma(0.02) * 0.5 * 32, 1e-3, "ramp");
  // A box of 1000 in 0 (voxels j = 8..19) with opacity and grey both rising from 0 at 0: the
  // plateau [8, 19] adds 11 voxels of sigma(0.05), each one-voxel edge, where the trilinear
  // field is linear, the integral of u * u, a third: sigma(0.05) * (11 + 2/3).
  const Volume box = make([](int i, int j, int k) {
    return (i >= 10 && i <= 21 && k >= 10 && k <= 21 && j >= 8 && j <= 19) ? 1000.0 : 0.0;
  });
  const TransferFunction ramp_opacity({{0, {1, 1, 1, 0.0f}}, {1000, {1, 1, 1, 0.05f}}}, "ramp");
  expect_centre(render(box, ramp_opacity, params(RenderMode::additive)), sigma(0.05) * (11 + 2.0 / 3), 2e-3, "box");
  // Past 1 it saturates, as a display does.
  expect_centre(render(uniform, constant_opacity(1000, 0.5f), params(RenderMode::additive)), 1.0, 1e-6, "saturated");
}

}  // namespace
}  // namespace dasray
