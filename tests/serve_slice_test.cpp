// The slice panes' server side: a slice message answers with the pixels `dasray slice` writes
// for the same plane, position and window (the library's reslice + window_level, plus the label
// overlay), a header that places them in the patient, and ROI statistics read from the voxels;
// bad values are refused with a reason.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "dasray/error.h"
#include "dasray/image.h"
#include "dasray/io.h"
#include "dasray/label_map.h"
#include "protocol.h"
#include "slice_renderer.h"
#include "test_support.h"

using namespace dasray;
using namespace dasray::serve;

namespace {

// Values v = i + 10 j + 100 k on 12 x 10 x 8 voxels (by default of 1 x 1.5 x 2 mm).
Volume ramp(Vec3 spacing = {1, 1.5, 2}, Vec3 origin = {-6, -7.5, -8}) {
  Volume v({12, 10, 8}, ScalarType::int16, spacing, origin);
  for (int k = 0; k < 8; ++k)
    for (int j = 0; j < 10; ++j)
      for (int i = 0; i < 12; ++i) v.set_value(i, j, k, i + 10 * j + 100 * k);
  v.update_range();
  return v;
}

struct Packed {
  nlohmann::json header;
  std::string image;
};

Packed unpack(const std::string& m) {
  std::uint32_t n = 0;
  for (int i = 0; i < 4; ++i) n |= std::uint32_t(static_cast<unsigned char>(m[i])) << (8 * i);
  return {nlohmann::json::parse(m.substr(4, n)), m.substr(4 + n)};
}

Image8 decode(const std::string& png) {
  const std::filesystem::path path = std::filesystem::temp_directory_path() / "serve_slice_test.png";
  std::ofstream(path, std::ios::binary) << png;
  Image8 image = read_png(path);
  std::filesystem::remove(path);
  return image;
}

SliceRequest slice_request(const std::string& text) {
  return parse_client_message(text).slice;
}

}  // namespace

TEST(ServeSlice, PixelsAreTheLibrarysSliceAndTheHeaderPlacesThem) {
  const auto scan = prepare_scan(ramp(), "ramp", 1, 0);
  const SliceRequest r = slice_request(R"({"type":"slice","seq":7,"plane":"coronal","position":-3,"window":300,"level":400})");
  const Packed p = unpack(render_slice(*scan, r, 0));
  const SliceImage expected_slice = reslice(scan->volume, make_plane(SliceOrientation::coronal, -3));
  const Image8 expected = window_level(expected_slice, 300, 400);
  const Image8 got = decode(p.image);
  ASSERT_EQ(got.width, expected.width);
  ASSERT_EQ(got.height, expected.height);
  ASSERT_EQ(got.channels, 1);
  EXPECT_EQ(got.pixels, expected.pixels);
  EXPECT_EQ(p.header["seq"], 7);
  EXPECT_EQ(p.header["plane"], "coronal");
  EXPECT_DOUBLE_EQ(p.header["position_mm"].get<double>(), -3);
  // P = -3 mm is j = (-3 + 7.5) / 1.5 = 3 of 10 planes, 1.5 mm apart.
  EXPECT_EQ(p.header["index"], 3);
  EXPECT_EQ(p.header["index_count"], 10);
  EXPECT_DOUBLE_EQ(p.header["step_mm"].get<double>(), 1.5);
  EXPECT_DOUBLE_EQ(p.header["position_range"][0].get<double>(), -7.5);
  EXPECT_DOUBLE_EQ(p.header["pixel_mm"].get<double>(), expected_slice.pixel_mm);
  EXPECT_DOUBLE_EQ(p.header["origin"][2].get<double>(), expected_slice.origin_mm.z);
  EXPECT_EQ(p.header["right"][0], 1);  // coronal: image right = patient's left
  EXPECT_EQ(p.header["down"][2], -1);  // image down = inferior
  // The same pixels, unencoded.
  SliceRequest raw = r;
  raw.encoding = "raw";
  const Packed q = unpack(render_slice(*scan, raw, 0));
  EXPECT_EQ(q.header["format"], "raw");
  EXPECT_EQ(q.header["channels"], 1);
  EXPECT_EQ(std::vector<std::uint8_t>(q.image.begin(), q.image.end()), expected.pixels);
}

TEST(ServeSlice, WindowDefaultsToTheScansAndTheCentre) {
  const auto scan = prepare_scan(ramp(), "ramp", 1, 0);
  const Packed p = unpack(render_slice(*scan, slice_request(R"({"type":"slice","plane":"axial"})"), 0));
  EXPECT_DOUBLE_EQ(p.header["window"].get<double>(), scan->volume.value_max() - scan->volume.value_min());
  EXPECT_DOUBLE_EQ(p.header["position_mm"].get<double>(), plane_position_of_centre(scan->volume, make_plane(SliceOrientation::axial, 0)));
}

TEST(ServeSlice, SlabIsTheLibrarysSlab) {
  const auto scan = prepare_scan(ramp(), "ramp", 1, 0);
  const Packed p = unpack(render_slice(
      *scan, slice_request(R"({"type":"slice","plane":"axial","position":0,"slab":4,"slab_mode":"minip","window":900,"level":450})"), 0));
  ResliceParams params;
  params.slab_mm = 4;
  params.slab_mode = SlabMode::minip;
  const Image8 expected = window_level(reslice(scan->volume, make_plane(SliceOrientation::axial, 0), params), 900, 450);
  EXPECT_EQ(decode(p.image).pixels, expected.pixels);
  EXPECT_EQ(p.header["slab_planes"], 3);
}

TEST(ServeSlice, LabelsOverlayAsTheLibraryDrawsThemAndHidingOneRemovesIt) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "serve_slice_labels";
  std::filesystem::create_directories(dir);
  Volume labels({12, 10, 8}, ScalarType::uint8, {1, 1.5, 2}, {-6, -7.5, -8});
  for (int k = 0; k < 8; ++k)
    for (int j = 2; j < 5; ++j)
      for (int i = 1; i < 4; ++i) labels.set_value(i, j, k, 2);
  labels.update_range();
  write_nrrd(dir / "labels.nrrd", labels);
  ScanExtras extras;
  const Volume scan_volume = ramp();
  extras.labels = load_scan_labels(dir / "labels.nrrd", "", scan_volume);
  const auto scan = prepare_scan(ramp(), "ramp", 1, 0, extras);
  ASSERT_EQ(scan->labels->present, std::vector<int>{2});
  const std::string text = R"({"type":"slice","plane":"axial","position":0,"window":1000,"level":500)";
  const Packed shown = unpack(render_slice(*scan, slice_request(text + "}"), 0));
  const SliceImage s = reslice(scan->volume, make_plane(SliceOrientation::axial, 0));
  const Image8 expected = overlay_labels(window_level(s, 1000, 500), s, labels, LabelColors{}, 0.4);
  const Image8 got = decode(shown.image);
  ASSERT_EQ(got.channels, 3);
  EXPECT_EQ(got.pixels, expected.pixels);
  EXPECT_NE(got.at(2, 3, 0), got.at(2, 3, 1));  // label 2 is green (ITK-SNAP's palette): not grey
  const Packed hidden =
      unpack(render_slice(*scan, slice_request(text + R"(,"labels":{"styles":[{"label":2,"visible":false}]}})"), 0));
  const Image8 h = decode(hidden.image);
  const Image8 grey = window_level(s, 1000, 500);
  for (int r = 0; r < h.height; ++r)
    for (int c = 0; c < h.width; ++c) ASSERT_EQ(h.at(c, r, 0), grey.at(c, r, 0));
  std::filesystem::remove_all(dir);
}

TEST(ServeSlice, RoiReadsTheVoxels) {
  // 1 mm voxels, voxel (6, 5, 4) at the origin: axial S = 0 is k = 4.
  const auto scan = prepare_scan(ramp({1, 1, 1}, {-6, -5, -4}), "ramp", 1, 0);
  // Radius 0: that voxel alone.
  const nlohmann::json one =
      roi_reply(*scan, slice_request(R"({"type":"roi","plane":"axial","position":0,"centre":[0,0,0],"radius":0})"));
  EXPECT_EQ(one["count"], 1);
  EXPECT_EQ(one["mean"], 6 + 50 + 400);
  EXPECT_EQ(one["sd"], 0);
  EXPECT_EQ(one["units"], "");
  // Radius 1 mm: it and its four neighbours in the plane, 456 -+ 1 and -+ 10: mean 456,
  // SD sqrt((1 + 1 + 100 + 100) / 5).
  const nlohmann::json five =
      roi_reply(*scan, slice_request(R"({"type":"roi","plane":"axial","position":0,"centre":[0,0,0],"radius":1})"));
  EXPECT_EQ(five["count"], 5);
  EXPECT_DOUBLE_EQ(five["mean"].get<double>(), 456);
  EXPECT_DOUBLE_EQ(five["sd"].get<double>(), std::sqrt(202.0 / 5));
  EXPECT_EQ(five["min"], 446);
  EXPECT_EQ(five["max"], 466);
}

TEST(ServeSlice, BadSliceMessagesAreRefusedWithAReason) {
  const auto refusal = [](const std::string& text) -> std::string {
    try {
      parse_client_message(text);
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(refusal(R"({"type":"slice","plane":"oblique"})").find("unknown plane 'oblique'"), std::string::npos);
  EXPECT_NE(refusal(R"({"type":"slice","position":"x"})").find("'position'"), std::string::npos);
  EXPECT_NE(refusal(R"({"type":"slice","position":1e300})").find("'position'"), std::string::npos);
  EXPECT_NE(refusal(R"({"type":"slice","window":0})").find("'window'"), std::string::npos);
  EXPECT_NE(refusal(R"({"type":"slice","slab":-1})").find("'slab'"), std::string::npos);
  EXPECT_NE(refusal(R"({"type":"slice","slab_mode":"max"})").find("slab_mode"), std::string::npos);
  EXPECT_NE(refusal(R"({"type":"slice","filter":"cubic"})").find("filter"), std::string::npos);
  EXPECT_NE(refusal(R"({"type":"slice","encoding":"jpeg"})").find("unknown encoding 'jpeg'"), std::string::npos);
  EXPECT_NE(refusal(R"({"type":"slice","labels":7})").find("'labels'"), std::string::npos);
  EXPECT_NE(refusal(R"({"type":"slice","labels":{"styles":[{"label":1.5}]}})").find("integer"), std::string::npos);
  EXPECT_NE(refusal(R"({"type":"slice","labels":{"styles":[{"label":1,"color":[2,0,0]}]}})").find("colour"),
            std::string::npos);
  EXPECT_NE(refusal(R"({"type":"roi","plane":"axial"})").find("'centre'"), std::string::npos);
  EXPECT_NE(refusal(R"({"type":"roi","centre":[0,0,0],"radius":-2})").find("'radius'"), std::string::npos);
  EXPECT_NE(refusal(R"({"type":"roi","centre":[0,0],"radius":2})").find("'centre'"), std::string::npos);
  EXPECT_NE(refusal(R"({"type":"orient","code":"XYZ"})").find("XYZ"), std::string::npos);
  EXPECT_NE(refusal(R"({"type":"orient","flips":["w"]})").find("w"), std::string::npos);
  EXPECT_NE(refusal(R"({"type":"orient","flips":"x"})").find("'flips'"), std::string::npos);
  EXPECT_EQ(parse_client_message(R"({"type":"orient","code":"RAS","flips":["x","z"]})").orient.flips.size(), 2u);
  // A plane that misses the volume is refused when rendered, not a crash.
  const auto scan = prepare_scan(ramp(), "ramp", 1, 0);
  try {
    render_slice(*scan, slice_request(R"({"type":"slice","plane":"axial","position":500})"), 0);
    ADD_FAILURE() << "a plane outside the volume was rendered";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("misses the volume"), std::string::npos);
  }
}
