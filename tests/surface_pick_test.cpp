// pick_surface: the world point a pixel of a view shows, against analytic surfaces and depths;
// probe_pixel_ray: one pixel's ray marched as render() draws it.
#include <gtest/gtest.h>

#include <cmath>

#include "dasray/camera.h"
#include "dasray/error.h"
#include "dasray/io.h"
#include "dasray/label_map.h"
#include "dasray/phantom.h"
#include "dasray/pixel_ray.h"
#include "dasray/prepared_volume.h"
#include "dasray/render.h"
#include "dasray/surface_pick.h"
#include "dasray/transfer_function.h"
#include "test_support.h"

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
  p.mode = RenderMode::iso;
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
      EXPECT_EQ(pick.rule, PickRule::first_hit);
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

namespace {

// A translucent box shell around an opaque core, 0.5 mm voxels: value 100 in voxels 8..55 on
// every axis, 1000 in 24..39, 0 elsewhere (int16, so render() takes the packet core). Along
// +y the shell's face (the trilinear value 50) is at index 7.5, the core's plateau starts at 24.
constexpr double kSpacing = 0.5, kOrigin = -16;
Volume shell_and_core(bool core = true, bool hollow = false) {
  Volume v({64, 64, 64}, ScalarType::int16, {kSpacing, kSpacing, kSpacing}, {kOrigin, kOrigin, kOrigin});
  for (int k = 0; k < 64; ++k)
    for (int j = 0; j < 64; ++j)
      for (int i = 0; i < 64; ++i) {
        auto in = [&](int lo, int hi) { return i >= lo && i <= hi && j >= lo && j <= hi && k >= lo && k <= hi; };
        const double value = core && in(24, 39) ? 1000 : hollow && in(12, 51) ? 0 : in(8, 55) ? 100 : 0;
        v.set_value(i, j, k, value);
      }
  v.update_range();
  return v;
}
double world_y(double index) { return kOrigin + index * kSpacing; }

// Opacity per voxel (0.5 mm) `shell` from value 50 on, fully opaque from 500 (the core): the
// shell's transmittance after L mm is (1 - shell)^(L / 0.5).
TransferFunction shell_tf(double shell) {
  const Rgba clear{1, 1, 1, 0}, skin{1, 0.8f, 0.7f, float(shell)}, bone{1, 1, 1, 1};
  return TransferFunction({{0, clear}, {49.9, clear}, {50.1, skin}, {499, skin}, {501, bone}, {1000, bone}});
}

RenderParams front_view(RenderMode mode) {
  RenderParams p;
  p.width = 64, p.height = 48;
  p.camera.orthographic = true;  // looks along +y (anterior view)
  p.mode = mode;
  return p;
}

}  // namespace

// The soft-tissue case: the user sees the translucent shell, not the core behind it. With an
// opacity per 0.5 mm voxel of 1 - 2^(-1/4), the shell's accumulated opacity reaches 0.5 exactly
// 2 mm past its face, in the composite modes; the first-hit modes find the face itself.
TEST(SurfacePick, TranslucentShellPicksWhereOpacityReachesAHalf) {
  const Volume v = shell_and_core();
  const TransferFunction tf = shell_tf(1 - std::pow(2.0, -0.25));
  for (RenderMode mode : {RenderMode::fixed, RenderMode::das}) {
    for (bool jitter : {true, false}) {
      RenderParams p = front_view(mode);
      p.jitter = jitter;
      const SurfacePick pick = pick_surface(v, tf, p, 32, 24);
      ASSERT_TRUE(pick.hit);
      EXPECT_EQ(pick.rule, PickRule::half_opacity);
      // Within a sample step (0.25 mm) of the analytic depth; the core starts 8 mm deeper.
      EXPECT_NEAR(pick.point_mm.y, world_y(7.5) + 2.0, 0.26) << "mode " << int(mode) << " jitter " << jitter;
      EXPECT_NEAR(pick.point_mm.x, 0, 1.2);  // the pixel's own ray, a pixel from the centre
      EXPECT_NEAR(pick.point_mm.z, 0, 1.2);
    }
  }
  RenderParams iso = front_view(RenderMode::iso);
  const SurfacePick face = pick_surface(v, tf, iso, 32, 24);  // T = the TF's first opaque value
  ASSERT_TRUE(face.hit);
  EXPECT_NEAR(face.point_mm.y, world_y(7.5), 0.01);
  iso.isovalue = 550;  // a bone threshold finds the core, which the composite picture hides
  const SurfacePick bone = pick_surface(v, tf, iso, 32, 24);
  ASSERT_TRUE(bone.hit);
  EXPECT_NEAR(bone.point_mm.y, world_y(23 + 450.0 / 900), 0.01);
}

// A faint hollow shell (opacity 0.02 per voxel: its two 2 mm walls gather ~0.15 in all) never
// reaches 0.5: the pick is where the ray gains the most, the front wall's face.
TEST(SurfacePick, FaintShellPicksTheLargestContribution) {
  const Volume v = shell_and_core(false, true);
  const TransferFunction tf = shell_tf(0.02);
  for (RenderMode mode : {RenderMode::fixed, RenderMode::das}) {
    const SurfacePick pick = pick_surface(v, tf, front_view(mode), 32, 24);
    ASSERT_TRUE(pick.hit);
    EXPECT_EQ(pick.rule, PickRule::max_contribution);
    EXPECT_GT(pick.point_mm.y, world_y(7.5) - 0.05);
    EXPECT_LT(pick.point_mm.y, world_y(7.5) + 0.4);
  }
  // Nothing opaque on the ray (outside the shell in x): a blank pixel is no hit.
  RenderParams p = front_view(RenderMode::fixed);
  p.crop = CropBox{0, 5, 0, 63, 0, 63};
  EXPECT_FALSE(pick_surface(v, tf, p, 32, 24).hit);
}

// MIP: the first point where the ray reaches its largest value, the core's plateau (index 24),
// to within a sample step.
TEST(SurfacePick, MipPicksTheMaximum) {
  const Volume v = shell_and_core();
  const SurfacePick pick = pick_surface(v, shell_tf(0.1), front_view(RenderMode::mip), 32, 24);
  ASSERT_TRUE(pick.hit);
  EXPECT_EQ(pick.rule, PickRule::extreme_value);
  EXPECT_GT(pick.point_mm.y, world_y(24) - 1e-3);
  EXPECT_LT(pick.point_mm.y, world_y(24) + 0.26);
}

// The probe's whole march is the picture's pixel, bit for bit (render() draws these on the
// packet core where it has one), and its depth the iso depth map's.
TEST(PixelRay, TheWholeMarchIsThePicturesPixel) {
  const Volume v = shell_and_core();
  const PreparedVolume prepared = PreparedVolume::borrow(v);
  const TransferFunction tf = shell_tf(0.1);
  for (RenderMode mode : {RenderMode::fixed, RenderMode::das, RenderMode::mip, RenderMode::iso, RenderMode::das_iso}) {
    for (bool ortho : {false, true}) {
      RenderParams p = front_view(mode);
      p.camera.orthographic = ortho;
      p.camera.azimuth_deg = 30, p.camera.elevation_deg = 20;
      p.clip = ClipPlane{{0.3, 0, 1}, 2};
      const RenderResult picture = render(prepared, tf, p);
      for (auto [px, py] : {std::pair{32, 24}, std::pair{20, 30}, std::pair{45, 10}, std::pair{0, 0}}) {
        probe_pixel_ray(prepared, tf, p, px, py, [&](const PixelRay& ray, const PixelRayMarch& march) {
          const std::size_t i = std::size_t(py) * p.width + px;
          const PixelRaySample s = march(INFINITY);
          const float* rgba = &picture.image.pixels[i * 4];
          EXPECT_EQ(s.color.r, rgba[0]) << int(mode) << " " << px << "," << py;
          EXPECT_EQ(s.color.a, rgba[3]) << int(mode) << " " << px << "," << py;
          if (mode == RenderMode::iso || mode == RenderMode::das_iso) {
            EXPECT_EQ(s.depth_mm, picture.depth_mm[i]);
          }
          if (!ray.met) {
            EXPECT_EQ(rgba[3], 0.0f);
          }
          // Cut at the entry, nothing is drawn; cut at the exit, all of it.
          if (ray.met) {
            EXPECT_EQ(march(ray.t_enter).color.a, 0.0f);
            EXPECT_EQ(march(ray.t_exit).color.a, s.color.a);
          }
        });
      }
    }
  }
}

// The head CT with the soft-tissue preset, as the viewer shows it: in the composite modes the
// pick lies where the user sees something -- not in front of the skin's first crossing, and
// never behind the bone, which the preset makes opaque (over the forehead the skin is thin and
// the point is on the bone) -- and the probe's march is the picture's pixel on real voxels,
// shaded (the packet core draws the picture).
TEST(SurfacePick, HeadCtSoftTissuePicksBetweenTheSkinAndTheBone) {
  DASRAY_REQUIRE_SHARED_DATA(dir);
  const PreparedVolume head(read_volume(dir / "ct_head_invesalius_0051" / "ct0051.nhdr"));
  const TransferFunction tf = make_preset("ct-soft", head.volume());
  RenderParams p;
  p.width = 160, p.height = 100;
  int bone_rays = 0;
  for (RenderMode mode : {RenderMode::fixed, RenderMode::das}) {
    p.mode = mode;
    for (auto [px, py] : {std::pair{80, 50}, std::pair{70, 40}, std::pair{90, 60}, std::pair{80, 30}}) {
      const SurfacePick pick = pick_surface(head, tf, p, px, py);
      RenderParams iso = p;
      iso.mode = RenderMode::iso;
      const SurfacePick skin = pick_surface(head, tf, iso, px, py);  // T = the preset's first opaque value
      iso.isovalue = 400;
      const SurfacePick bone = pick_surface(head, tf, iso, px, py);
      ASSERT_TRUE(pick.hit && skin.hit) << px << "," << py;
      EXPECT_GE(pick.depth_mm, skin.depth_mm - 0.5) << px << "," << py;
      if (bone.hit) {
        EXPECT_LT(pick.depth_mm, bone.depth_mm + 1.0) << px << "," << py;
      }
      bone_rays += bone.hit;
    }
  }
  EXPECT_GE(bone_rays, 4);  // the check above was made
  for (RenderMode mode : {RenderMode::fixed, RenderMode::das, RenderMode::mip, RenderMode::iso}) {
    p.mode = mode;
    const RenderResult picture = render(head, tf, p);
    for (int py = 5; py < p.height; py += 19)
      for (int px = 7; px < p.width; px += 23)
        probe_pixel_ray(head, tf, p, px, py, [&](const PixelRay&, const PixelRayMarch& march) {
          const PixelRaySample s = march(INFINITY);
          const float* rgba = &picture.image.pixels[(std::size_t(py) * p.width + px) * 4];
          EXPECT_EQ(s.color.r, rgba[0]) << int(mode) << " " << px << "," << py;
          EXPECT_EQ(s.color.g, rgba[1]) << int(mode) << " " << px << "," << py;
          EXPECT_EQ(s.color.a, rgba[3]) << int(mode) << " " << px << "," << py;
        });
  }
}

// Label surfaces are part of the composite picture: with the scan transparent, the pick is on
// the label's sphere (radius 10 voxels, less what the one-voxel smoothing rounds off) -- where
// the viewer draws it, which rendering the view in the iso mode never saw.
TEST(SurfacePick, LabelSurfacesArePicked) {
  Volume scan({48, 48, 48}, ScalarType::int16);
  scan.update_range();
  Volume labels({48, 48, 48}, ScalarType::uint16);
  for (int k = 0; k < 48; ++k)
    for (int j = 0; j < 48; ++j)
      for (int i = 0; i < 48; ++i)
        if ((i - 23.5) * (i - 23.5) + (j - 23.5) * (j - 23.5) + (k - 23.5) * (k - 23.5) <= 100) labels.set_value(i, j, k, 3);
  labels.update_range();
  const LabelScene scene(labels, LabelColors{});
  RenderParams p = front_view(RenderMode::fixed);
  p.labels = &scene;
  const SurfacePick pick = pick_surface(scan, transparent_transfer_function(), p, 32, 24);
  ASSERT_TRUE(pick.hit);
  EXPECT_EQ(pick.rule, PickRule::half_opacity);
  const Vec3 centre{23.5, 23.5, 23.5};
  EXPECT_NEAR(length(pick.point_mm - centre), 10, 0.6);
  EXPECT_LT(pick.point_mm.y, centre.y);  // the near side
}

// With a gradient-opacity curve the opacity depends on the shading gradient, so the pick marches
// shaded, as the picture does: the depth is the one the picture's own opacity gives (the cut
// march against the whole one, shaded and unshaded pictures being different).
TEST(SurfacePick, GradientOpacityPicksOnThePicturesOpacity) {
  const Volume v = shell_and_core();
  TransferFunction tf = shell_tf(1 - std::pow(2.0, -0.25));
  tf.set_gradient_opacity({{0, 1.0f}, {50, 1.0f}, {100, 0.2f}});
  RenderParams p = front_view(RenderMode::fixed);
  const PreparedVolume prepared = PreparedVolume::borrow(v);
  const SurfacePick pick = pick_surface(prepared, tf, p, 32, 24);
  ASSERT_TRUE(pick.hit);
  probe_pixel_ray(prepared, tf, p, 32, 24, [&](const PixelRay&, const PixelRayMarch& march) {
    EXPECT_GE(march(pick.depth_mm).color.a, 0.5f);
    EXPECT_LT(march(pick.depth_mm - 0.01).color.a, 0.5f);
  });
}
