// Crop box, clip plane and cancellation against analytic answers on a constant cube: what is
// kept must render exactly as Beer–Lambert over the kept length, what is cut must be empty.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>

#include "clip_options.h"
#include "dasray/error.h"
#include "dasray/phantom.h"
#include "dasray/render.h"

using namespace dasray;

namespace {

constexpr int kN = 32;        // cube side, voxels (spacing 1, origin 0: world = index)
constexpr int kPixels = 96;   // image side
constexpr float kOpacity = 0.02f;

RenderParams anterior_ortho() {
  RenderParams p;
  p.width = p.height = kPixels;
  p.camera.orthographic = true;  // rays along +y (anterior view), world x constant per column
  p.shading.enabled = false;
  p.early_termination = false;
  return p;
}

const Volume& cube() {
  static const Volume v = make_constant({kN, kN, kN}, 5.0);
  return v;
}

TransferFunction constant_tf() { return TransferFunction({{4, {1, 1, 1, kOpacity}}, {6, {1, 1, 1, kOpacity}}}); }

double alpha_over(double voxels) { return 1.0 - std::pow(1.0 - kOpacity, voxels); }

// Whether the ray of pixel (x, y) passes through world x in [lo, hi] and inside the cube's z.
bool column_inside(const RenderParams& p, int x, int y, double lo, double hi) {
  const Ray r = Camera::fit(p.camera, cube(), p.width, p.height).ray(x, y);
  return r.origin.x >= lo && r.origin.x <= hi && r.origin.z >= -0.5 && r.origin.z <= kN - 0.5;
}

}  // namespace

TEST(Crop, HalfDepthGivesBeerLambertOverHalfTheLength) {
  RenderParams p = anterior_ortho();
  p.crop = CropBox{0, kN - 1, 0, kN / 2 - 1, 0, kN - 1};
  const RenderResult r = render(cube(), constant_tf(), p);
  EXPECT_NEAR(r.image.at(kPixels / 2, kPixels / 2, 3), alpha_over(kN / 2), 1e-3);
}

TEST(Crop, HalfWidthCoversExactlyTheKeptColumns) {
  RenderParams p = anterior_ortho();
  p.crop = CropBox{0, kN / 2 - 1, 0, kN - 1, 0, kN - 1};
  const RenderResult r = render(cube(), constant_tf(), p);
  int covered = 0;
  for (int y = 0; y < kPixels; ++y)
    for (int x = 0; x < kPixels; ++x) {
      const bool inside = column_inside(p, x, y, -0.5, kN / 2 - 0.5);
      ASSERT_EQ(r.image.at(x, y, 3) > 0, inside) << "pixel " << x << "," << y;
      if (inside) {
        EXPECT_NEAR(r.image.at(x, y, 3), alpha_over(kN), 1e-3);
        ++covered;
        // Anterior view: the patient's right (low x) is on the image left.
        EXPECT_LT(x, kPixels / 2);
      }
    }
  EXPECT_GT(covered, 0);
}

TEST(ClipPlane, ThroughTheCentreBlanksTheRemovedHalf) {
  const double centre = (kN - 1) / 2.0;
  RenderParams p = anterior_ortho();
  p.clip = ClipPlane{{1, 0, 0}, centre};  // keeps x <= centre: the patient's right
  const RenderResult kept_right = render(cube(), constant_tf(), p);
  p.clip = ClipPlane{{-1, 0, 0}, -centre};  // keeps x >= centre
  const RenderResult kept_left = render(cube(), constant_tf(), p);
  for (int y = 0; y < kPixels; ++y)
    for (int x = 0; x < kPixels; ++x) {
      ASSERT_EQ(kept_right.image.at(x, y, 3) > 0, column_inside(p, x, y, -0.5, centre)) << x << "," << y;
      ASSERT_EQ(kept_left.image.at(x, y, 3) > 0, column_inside(p, x, y, centre, kN - 0.5)) << x << "," << y;
    }
}

TEST(ClipPlane, FacingTheCameraCutsTheDepth) {
  RenderParams p = anterior_ortho();
  p.clip = ClipPlane{{0, 1, 0}, kN / 4.0 - 0.5};  // keeps y <= 7.5: the front quarter
  const RenderResult r = render(cube(), constant_tf(), p);
  EXPECT_NEAR(r.image.at(kPixels / 2, kPixels / 2, 3), alpha_over(kN / 4), 1e-3);
  // DAS takes the same narrowed interval: the plane and the equivalent crop box (y 0..7, the
  // same [-0.5, 7.5]) render the same pixel.
  p.mode = RenderMode::das;
  const RenderResult das_clip = render(cube(), constant_tf(), p);
  p.clip.reset();
  p.crop = CropBox{0, kN - 1, 0, kN / 4 - 1, 0, kN - 1};
  const RenderResult das_crop = render(cube(), constant_tf(), p);
  EXPECT_GT(das_clip.image.at(kPixels / 2, kPixels / 2, 3), 0.1f);
  EXPECT_NEAR(das_clip.image.at(kPixels / 2, kPixels / 2, 3), das_crop.image.at(kPixels / 2, kPixels / 2, 3), 1e-5);
}

TEST(ClipPlane, AndCropTogetherKeepTheirIntersection) {
  RenderParams p = anterior_ortho();
  p.crop = CropBox{0, kN - 1, 0, kN / 2 - 1, 0, kN - 1};  // y 0..15
  p.clip = ClipPlane{{0, -1, 0}, -(kN / 4.0 - 0.5)};      // y >= 7.5
  const RenderResult r = render(cube(), constant_tf(), p);
  EXPECT_NEAR(r.image.at(kPixels / 2, kPixels / 2, 3), alpha_over(kN / 4), 1e-3);
}

TEST(Cancel, AFlagSetBeforeRenderingReturnsAtOnceMarkedCancelled) {
  const std::atomic<bool> cancel{true};
  RenderParams p = anterior_ortho();
  p.cancel = &cancel;
  const RenderResult r = render(cube(), constant_tf(), p);
  EXPECT_TRUE(r.stats.cancelled);
  EXPECT_EQ(r.stats.rays, 0);
  EXPECT_EQ(r.stats.samples, 0);
  const std::atomic<bool> go{false};
  p.cancel = &go;
  const RenderResult full = render(cube(), constant_tf(), p);
  EXPECT_FALSE(full.stats.cancelled);
  EXPECT_GT(full.stats.rays, 0);
}

TEST(Clip, BadBoxesAndPlanesAreRefused) {
  RenderParams p = anterior_ortho();
  p.crop = CropBox{10, 5, 0, 1, 0, 1};
  EXPECT_THROW(render(cube(), constant_tf(), p), Error);
  p.crop.reset();
  p.clip = ClipPlane{{0, 0, 0}, 1};
  EXPECT_THROW(render(cube(), constant_tf(), p), Error);
  p.clip = ClipPlane{{1, 0, 0}, NAN};
  EXPECT_THROW(render(cube(), constant_tf(), p), Error);
}

TEST(ClipOptions, ParseCommaListsAndRefuseMalformedOnes) {
  const CropBox c = cli::parse_crop("0,10,2,20,3.5,30");
  EXPECT_EQ(c.x1, 10);
  EXPECT_EQ(c.z0, 3.5);
  const ClipPlane plane = cli::parse_clip("0,0,1,-12.5");
  EXPECT_EQ(plane.normal.z, 1);
  EXPECT_EQ(plane.d, -12.5);
  for (const char* bad : {"", "1,2,3,4,5", "1,2,3,4,5,6,7", "1,2,x,4,5,6", "1,2,3,4,5,6,", "1,,3,4,5,6", "nan,1,2,3,4,5"})
    EXPECT_THROW(cli::parse_crop(bad), Error) << bad;
  EXPECT_THROW(cli::parse_clip("1,0,0"), Error);
  EXPECT_THROW(cli::parse_clip("1,0,0,inf"), Error);
}
