// Ray–box slab test and the orbit camera.
#include <gtest/gtest.h>

#include <cmath>

#include "dasray/camera.h"
#include "dasray/error.h"

using namespace dasray;

namespace {
const Box kUnit{{0, 0, 0}, {1, 1, 1}};
}

TEST(RayBox, HitsThroughTheMiddle) {
  double t0, t1;
  ASSERT_TRUE(intersect_box({{-1, 0.5, 0.5}, {1, 0, 0}}, kUnit, &t0, &t1));
  EXPECT_DOUBLE_EQ(t0, 1.0);
  EXPECT_DOUBLE_EQ(t1, 2.0);
}

TEST(RayBox, Misses) {
  double t0, t1;
  EXPECT_FALSE(intersect_box({{-1, 1.5, 0.5}, {1, 0, 0}}, kUnit, &t0, &t1));
  EXPECT_FALSE(intersect_box({{-1, -1, 0.5}, normalize({-1, 1, 0})}, kUnit, &t0, &t1));
  // Pointing away: the box is behind the origin.
  EXPECT_FALSE(intersect_box({{2, 0.5, 0.5}, {1, 0, 0}}, kUnit, &t0, &t1));
}

TEST(RayBox, GrazesAnEdge) {
  double t0, t1;
  // Along the edge y = 1, z = 1: parallel to two slabs, on their boundary.
  ASSERT_TRUE(intersect_box({{-1, 1, 1}, {1, 0, 0}}, kUnit, &t0, &t1));
  EXPECT_DOUBLE_EQ(t0, 1.0);
  EXPECT_DOUBLE_EQ(t1, 2.0);
  // Diagonal through the corner (1, 1, z) only: a zero-length touch.
  ASSERT_TRUE(intersect_box({{0, 2, 0.5}, normalize({1, -1, 0})}, kUnit, &t0, &t1));
  EXPECT_NEAR(t0, t1, 1e-12);
}

TEST(RayBox, StartsInside) {
  double t0, t1;
  ASSERT_TRUE(intersect_box({{0.25, 0.5, 0.5}, {1, 0, 0}}, kUnit, &t0, &t1));
  EXPECT_DOUBLE_EQ(t0, 0.0);
  EXPECT_DOUBLE_EQ(t1, 0.75);
}

TEST(Camera, AnteriorViewPutsPatientRightOnImageLeft) {
  const Camera cam({}, {0, 0, 0}, 10, 64, 64);
  // LPS: +x is the patient's left, so the image's right must point along +x.
  EXPECT_NEAR(cam.right().x, 1.0, 1e-12);
  EXPECT_NEAR(cam.up().z, 1.0, 1e-12);
  EXPECT_NEAR(cam.forward().y, 1.0, 1e-12);  // looking from anterior (-y) towards posterior
}

TEST(Camera, AzimuthNinetyLooksFromThePatientsLeft) {
  CameraParams p;
  p.azimuth_deg = 90;
  const Camera cam(p, {0, 0, 0}, 10, 64, 64);
  EXPECT_NEAR(cam.eye().x > 0 ? 1 : 0, 1, 0);
  EXPECT_NEAR(cam.forward().x, -1.0, 1e-12);
}

TEST(Camera, CentralPixelRayHitsTheCentreAndTheSphereFits) {
  const Vec3 centre{5, -3, 2};
  for (bool ortho : {false, true}) {
    CameraParams p;
    p.orthographic = ortho;
    p.elevation_deg = 30;
    const Camera cam(p, centre, 10, 65, 65);
    const Ray r = cam.ray(32, 32);
    const Vec3 to_c = centre - r.origin;
    EXPECT_NEAR(length(to_c - r.direction * dot(to_c, r.direction)), 0.0, 1e-9);
    // The top-centre pixel's ray passes within the sphere's radius but close to it.
    const Ray top = cam.ray(32, 0);
    const Vec3 to_top = centre - top.origin;
    const double miss = length(to_top - top.direction * dot(to_top, top.direction));
    EXPECT_LT(miss, 10.0);
    EXPECT_GT(miss, 9.0);
  }
}

TEST(Camera, ElevationNinetyIsWellDefined) {
  CameraParams p;
  p.elevation_deg = 90;
  const Camera cam(p, {0, 0, 0}, 1, 8, 8);
  EXPECT_NEAR(cam.forward().z, -1.0, 1e-12);
  EXPECT_TRUE(std::isfinite(cam.right().x) && length(cam.right()) > 0.99);
}

TEST(Camera, RejectsBadParameters) {
  CameraParams p;
  p.zoom = 0;
  EXPECT_THROW(Camera(p, {}, 1, 8, 8), Error);
  EXPECT_THROW(Camera({}, {}, 1, 0, 8), Error);
}
