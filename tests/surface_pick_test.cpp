// pick_surface: the world point a pixel of a view shows, against analytic surfaces.
#include <gtest/gtest.h>

#include <cmath>

#include "dasray/camera.h"
#include "dasray/error.h"
#include "dasray/phantom.h"
#include "dasray/surface_pick.h"
#include "dasray/transfer_function.h"

using namespace dasray;

namespace {

// value = 10 j: the isosurface T = 200 is the plane j = 20, which the anterior view (looking
// along +y, LPS) meets face on. Trilinear is exact on a ramp, so the hit is analytic.
Volume ramp() {
  Volume v = make_ramp({64, 64, 64}, 0, {0, 10, 0});
  v.set_spacing_mm({0.8, 1.0, 1.2});
  v.set_origin_mm({-20, -30, 5});
  return v;
}

RenderParams view(bool ortho) {
  RenderParams p;
  p.width = 96;
  p.height = 64;
  p.camera.orthographic = ortho;
  p.isovalue = 200;
  return p;
}

}  // namespace

TEST(SurfacePick, FindsTheIsoplaneAtEveryPixel) {
  const Volume v = ramp();
  const TransferFunction tf = make_window(300, 600);
  for (bool ortho : {false, true}) {
    const RenderParams p = view(ortho);
    const Camera cam = Camera::fit(p.camera, v, p.width, p.height);
    for (auto [px, py] : {std::pair{48, 32}, std::pair{38, 22}, std::pair{58, 44}}) {
      const SurfacePick pick = pick_surface(v, tf, p, px, py);
      ASSERT_TRUE(pick.hit) << px << "," << py;
      EXPECT_DOUBLE_EQ(pick.isovalue, 200);
      EXPECT_NEAR(pick.point_mm.y, -30 + 20 * 1.0, 1e-3) << "ortho " << ortho;
      // On the pixel's own ray.
      const Ray ray = cam.ray(px, py);
      const Vec3 along = ray.origin + ray.direction * pick.depth_mm;
      EXPECT_NEAR(along.x, pick.point_mm.x, 1e-9);
      EXPECT_NEAR(along.z, pick.point_mm.z, 1e-9);
    }
  }
}

TEST(SurfacePick, TheClipPlaneRemovesWhatItCuts) {
  const Volume v = ramp();
  RenderParams p = view(true);
  // Keep x <= 0 (the patient's right, the image left from the front): a pixel on the right
  // half looks through removed space and misses, one on the left still finds the plane.
  p.clip = ClipPlane{{1, 0, 0}, 0};
  const TransferFunction tf = make_window(300, 600);
  const SurfacePick left = pick_surface(v, tf, p, 40, 32);
  ASSERT_TRUE(left.hit);
  EXPECT_LT(left.point_mm.x, 0);
  EXPECT_NEAR(left.point_mm.y, -10, 1e-3);
  EXPECT_FALSE(pick_surface(v, tf, p, 56, 32).hit);
}

TEST(SurfacePick, MissesAndRefusesPixelsOutsideTheImage) {
  const Volume v = ramp();
  RenderParams p = view(false);
  p.isovalue = 5000;  // above every value: no surface
  EXPECT_FALSE(pick_surface(v, make_window(300, 600), p, 48, 32).hit);
  EXPECT_THROW(pick_surface(v, make_window(300, 600), p, 96, 0), Error);
  EXPECT_THROW(pick_surface(v, make_window(300, 600), p, 0, -1), Error);
}
