// First-picture defaults (dasray/first_picture.h, dasray/orientation.h): the Otsu split, the
// percentile presets, the modality rules, framing to the content and the empty-render reasons.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

#include "dasray/first_picture.h"
#include "dasray/orientation.h"

using namespace dasray;

namespace {

// Deterministic noise in [0, 1).
double hash01(std::int64_t i) {
  std::uint64_t x = static_cast<std::uint64_t>(i) * 0x9E3779B97F4A7C15ull;
  x ^= x >> 29;
  x *= 0xBF58476D1CE4E5B9ull;
  x ^= x >> 32;
  return double(x >> 11) / double(1ull << 53);
}

// A noisy background (0..30) around a sphere of material A (100) holding a core of B (200).
Volume two_materials(ScalarType type = ScalarType::uint8, int n = 48) {
  Volume v({n, n, n}, type);
  const double c = (n - 1) / 2.0;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const double r = std::sqrt((i - c) * (i - c) + (j - c) * (j - c) + (k - c) * (k - c));
        double value = 30 * hash01(v.index(i, j, k));
        if (r < 0.35 * n) value = 100 + 10 * hash01(v.index(i, j, k));
        if (r < 0.2 * n) value = 200;
        v.set_value(i, j, k, value);
      }
  v.update_range();
  return v;
}

}  // namespace

TEST(FirstPicture, OtsuSplitLiesBetweenNoisyBackgroundAndTheMaterial) {
  const ValueStats s = value_stats(two_materials());
  EXPECT_GT(s.split, 30);
  EXPECT_LT(s.split, 100);
  EXPECT_GE(s.fg_p01, 99);  // within a bin (255 / 4095) of the material
  EXPECT_LE(s.fg_p995, 200);
  EXPECT_NEAR(s.fg_p9999, 200, 1);
}

TEST(FirstPicture, IsoModesOfNonHuDataUseTheSplitAsIsovalue) {
  const Volume v = two_materials();
  const FirstPicture f = choose_first_picture(v, nullptr, RenderMode::das_iso);
  EXPECT_EQ(f.preset, "gray");
  EXPECT_GT(f.isovalue, 30);
  EXPECT_LT(f.isovalue, 100);
  EXPECT_NE(f.reason.find("no modality, no units: preset gray"), std::string::npos) << f.reason;
  // The surface colour is light (not the dark grey of a ramp's low end).
  const Rgba c = f.tf.evaluate(f.isovalue);
  EXPECT_GT(c.r + c.g + c.b, 2.0f);
  // A render finds the material's surface all round: the image is not empty and is lit.
  RenderParams p;
  p.mode = RenderMode::das_iso;
  p.width = p.height = 32;
  p.isovalue = f.isovalue;
  const RenderResult r = render(v, f.tf, p);
  EXPECT_FALSE(image_is_empty(r.image));
}

TEST(FirstPicture, ModalityRules) {
  Volume hu({8, 8, 8}, ScalarType::int16);
  hu.set_value(0, 0, 0, -1024);
  hu.set_value(1, 0, 0, 1500);
  hu.update_range();
  EXPECT_EQ(choose_first_picture(hu, nullptr, RenderMode::fixed).preset, "ct-bone");
  EXPECT_EQ(choose_first_picture(hu, nullptr, RenderMode::fixed).reason, "CT in HU: preset ct-bone");
  // MIP keeps a percentile window even for HU data (ct-bone's 1500 HU top saturates bone).
  EXPECT_EQ(choose_first_picture(hu, nullptr, RenderMode::mip).preset, "gray-mip");
  MedicalInfo mr;
  mr.modality = "MR";
  const Volume v = two_materials(ScalarType::uint16);
  EXPECT_EQ(choose_first_picture(v, &mr, RenderMode::fixed).preset, "mr-default");
  EXPECT_EQ(choose_first_picture(v, &mr, RenderMode::mip).preset, "mr-mip");
  const std::string reason = choose_first_picture(v, &mr, RenderMode::fixed).reason;
  EXPECT_NE(reason.find("MR, no units: preset mr-default, window from the 1st-99.5th percentile of the foreground"),
            std::string::npos)
      << reason;
  // A NIfTI description naming a sequence counts as MR; a header window is used when present.
  MedicalInfo t1;
  t1.description = "T1 MPRAGE";
  EXPECT_EQ(choose_first_picture(v, &t1, RenderMode::fixed).kind, ScanKind::mr);
  mr.default_window = WindowLevel{150, 100};
  const FirstPicture windowed = choose_first_picture(v, &mr, RenderMode::fixed);
  EXPECT_EQ(windowed.preset, "dicom-window");
  EXPECT_DOUBLE_EQ(windowed.tf.value_lo(), 100);
  EXPECT_DOUBLE_EQ(windowed.tf.value_hi(), 200);
  // The viewer's default preset comes from the same rule.
  EXPECT_EQ(default_preset_name(hu), "ct-bone");
  EXPECT_EQ(default_preset_name(v), "gray");
}

TEST(FirstPicture, NumbersPrintAsIntegersWhenTheyAre) {
  EXPECT_EQ(number_text(50), "50");
  EXPECT_EQ(number_text(-1024), "-1024");
  EXPECT_EQ(number_text(0.25), "0.25");
}

TEST(Framing, VisibleBoxHugsTheMaterialAndFitsTheFrame) {
  // A small opaque cube off-centre in a big empty volume.
  Volume v({64, 64, 64}, ScalarType::uint8);
  for (int k = 40; k < 56; ++k)
    for (int j = 8; j < 24; ++j)
      for (int i = 8; i < 24; ++i) v.set_value(i, j, k, 200);
  v.update_range();
  const TransferFunction tf({{100, {1, 1, 1, 0}}, {150, {1, 1, 1, 1}}});
  const MacrocellGrid cells(v);
  const std::optional<Box> box = visible_index_box(v, cells, tf, RenderMode::fixed, NAN, std::nullopt);
  ASSERT_TRUE(box);
  EXPECT_LE(box->lo.x, 8);
  EXPECT_GE(box->hi.x, 23);
  EXPECT_GE(box->lo.x, 0);
  EXPECT_LE(box->hi.x, 31.5);
  EXPECT_GE(box->lo.z, 31.5);
  // Rendered with the fitted camera, the cube spans most of the frame; with the volume's
  // bounding sphere it is small.
  RenderParams p;
  p.width = p.height = 64;
  p.camera.orthographic = true;
  auto span = [&](const RenderParams& params) {
    const RenderResult r = render(v, tf, params);
    int x0 = 64, x1 = -1, y0 = 64, y1 = -1;
    for (int y = 0; y < 64; ++y)
      for (int x = 0; x < 64; ++x)
        if (r.image.pixels[(std::size_t(y) * 64 + x) * 4 + 3] > 0.05f)
          x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
    return std::max(x1 - x0 + 1, y1 - y0 + 1) / 64.0;
  };
  const double before = span(p);
  p.camera = fit_camera_to_box(p.camera, v, *box, 64, 64);
  const double after = span(p);
  EXPECT_LT(before, 0.4);
  EXPECT_GT(after, 0.7);
  EXPECT_LT(after, 0.95);
  // Nothing visible: no box.
  const TransferFunction none({{250, {1, 1, 1, 0}}, {255, {1, 1, 1, 1}}});
  EXPECT_FALSE(visible_index_box(v, cells, none, RenderMode::fixed, NAN, std::nullopt));
}

TEST(Framing, AThinScanIsViewedAlongItsThinAxis) {
  Volume forearm({64, 64, 3}, ScalarType::uint16, {0.5, 0.5, 1.5});  // 32 x 32 x 4.5 mm
  std::string why;
  const CameraParams c = default_view_for_shape(forearm, {}, &why);
  EXPECT_EQ(c.elevation_deg, 90);
  EXPECT_NE(why.find("superior-inferior"), std::string::npos) << why;
  Volume cube({32, 32, 32}, ScalarType::uint8);
  why.clear();
  EXPECT_EQ(default_view_for_shape(cube, {}, &why).elevation_deg, 0);
  EXPECT_TRUE(why.empty());
}

TEST(EmptyRender, NamesTheLikelyReason) {
  Volume v({16, 16, 16}, ScalarType::uint8);
  v.set_value(3, 3, 3, 255);
  v.update_range();
  RenderParams p;
  const TransferFunction lung = make_preset("ct-lung", v);
  std::string why = empty_render_reason(v, lung, p, NAN);
  EXPECT_NE(why.find("opaque only over -950..-450"), std::string::npos) << why;
  EXPECT_NE(why.find("data range is 0..255"), std::string::npos) << why;
  p.crop = CropBox{20, 30, 0, 15, 0, 15};
  why = empty_render_reason(v, lung, p, NAN);
  EXPECT_NE(why.find("crop box 20,30,0,15,0,15 keeps no voxel"), std::string::npos) << why;
  p.crop.reset();
  p.clip = ClipPlane{{1, 0, 0}, -100};
  EXPECT_NE(empty_render_reason(v, lung, p, NAN).find("clip plane removes the whole volume"), std::string::npos);
  p.clip.reset();
  p.mode = RenderMode::iso;
  why = empty_render_reason(v, lung, p, 300);
  EXPECT_NE(why.find("isovalue 300 is outside the data range 0..255"), std::string::npos) << why;
  // And the renders really are empty.
  RenderParams q;
  q.width = q.height = 16;
  EXPECT_TRUE(image_is_empty(render(v, lung, q).image));
}

TEST(Orientation, CodesRoundTrip) {
  EXPECT_EQ(orientation_code(Mat3::identity()), "LPS");
  for (const char* code : {"RAS", "LPI", "ASL", "IRP", "SAR"}) EXPECT_EQ(orientation_code(direction_from_code(code)), code);
  EXPECT_THROW(direction_from_code("RLS"), Error);
  EXPECT_THROW(direction_from_code("RA"), Error);
  // Setting a code keeps the centre; flipping twice restores the volume's placement.
  Volume v({10, 20, 30}, ScalarType::uint8, {1, 2, 3}, {5, 6, 7});
  const Vec3 centre = world_center(v);
  set_orientation(v, "RAS");
  EXPECT_NEAR(length(world_center(v) - centre), 0, 1e-9);
  EXPECT_EQ(orientation_code(v.direction()), "RAS");
  flip_axis(v, 2);
  EXPECT_EQ(orientation_code(v.direction()), "RAI");
  flip_axis(v, 2);
  EXPECT_EQ(orientation_code(v.direction()), "RAS");
  EXPECT_NEAR(length(world_center(v) - centre), 0, 1e-9);
}
