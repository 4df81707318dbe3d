// Slicer presets.xml import (every attribute, each quirk of real files) and the built-in
// clinical set (each renders; a MIP preset renders as MIP).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>

#include "dasray/image.h"
#include "dasray/render.h"
#include "dasray/volume_property.h"
#include "test_support.h"

namespace dasray {
namespace {

constexpr const char* kQuirks = R"(<?xml version="1.0" encoding="utf-8"?>
<MRML>
  <VolumeProperty name="Full" scalarOpacity="4 0 0 100 0.5  " gradientOpacity="4 0 1 255 0.5" colorTransfer="8 0 1 0 0 200 0 0 1 "
    shade="1" ambient="0.3" diffuse="0.6" specular="0.4" specularPower="20" interpolation="0" effectiveRange="0 100"/>
  <VolumeProperty name="Malformed" scalarOpacity="4 -1000 0 1000 1" colorTransfer="4 0 1 1 1" effectiveRange="-250.0.0 1550.0" />
  <VolumeProperty name="Repeated" scalarOpacity="8 0 0 50 0.2 50 0.8 100 1" colorTransfer="8 0 0 0 0 100 1 1 1" effectiveRange="0 -1"/>
  <VolumeProperty name="OddCount" scalarOpacity="5 0 0 100 1 7" colorTransfer="4 0 1 1 1"/>
  <VolumeProperty name="ShortCount" scalarOpacity="6 0 0 100 1" colorTransfer="4 0 1 1 1"/>
  <VolumeProperty name="NotANumber" scalarOpacity="4 0 0 100 1" colorTransfer="4 abc 1 1 1"/>
  <VolumeProperty name="NoColour" scalarOpacity="4 0 0 100 1"/>
  <VolumeProperty name="Mine-MIP" scalarOpacity="8 -3024 0 -600 0 700 1 3071 1" colorTransfer="4 0 1 1 1"/>
</MRML>
)";

const std::string* find_reason(const PresetFile& f, const std::string& name) {
  for (const auto& [n, why] : f.rejected)
    if (n == name) return &why;
  return nullptr;
}

TEST(SlicerPresets, ReadsEveryAttribute) {
  const PresetFile f = parse_slicer_presets(kQuirks, "quirks.xml");
  const VolumeProperty& p = find_preset(f, "Full", "quirks.xml");
  EXPECT_TRUE(p.shading.enabled);
  EXPECT_FLOAT_EQ(p.shading.ambient, 0.3f);
  EXPECT_FLOAT_EQ(p.shading.diffuse, 0.6f);
  EXPECT_FLOAT_EQ(p.shading.specular, 0.4f);
  EXPECT_FLOAT_EQ(p.shading.shininess, 20.0f);
  EXPECT_EQ(p.interpolation, Filter::nearest);
  EXPECT_EQ(p.mode, RenderMode::fixed);
  ASSERT_TRUE(p.effective_range);
  EXPECT_EQ(*p.effective_range, (std::pair<double, double>{0, 100}));
  ASSERT_EQ(p.tf.gradient_opacity().size(), 2u);
  EXPECT_EQ(p.tf.gradient_opacity()[1].magnitude, 255);
  EXPECT_EQ(p.tf.gradient_opacity()[1].opacity, 0.5f);
  EXPECT_TRUE(p.tf.has_gradient_opacity());
  EXPECT_FLOAT_EQ(p.tf.gradient_factor(127.5), 0.75f);
  // Colour and opacity merged on the union of their nodes (0, 100, 200), exactly.
  ASSERT_EQ(p.tf.points().size(), 3u);
  const Rgba mid = p.tf.evaluate(100);
  EXPECT_FLOAT_EQ(mid.r, 0.5f);
  EXPECT_FLOAT_EQ(mid.b, 0.5f);
  EXPECT_FLOAT_EQ(mid.a, 0.5f);
  const Rgba q = p.tf.evaluate(150);
  EXPECT_FLOAT_EQ(q.r, 0.25f);
  EXPECT_FLOAT_EQ(q.a, 0.5f);  // beyond the last opacity node: constant
}

TEST(SlicerPresets, RepairsWhatSlicerRepairsAndRefusesTheRestByName) {
  const PresetFile f = parse_slicer_presets(kQuirks, "quirks.xml");
  // "-250.0.0": its numeric prefix, as Slicer's atof reads it, with a warning.
  const VolumeProperty& m = find_preset(f, "Malformed", "quirks.xml");
  ASSERT_TRUE(m.effective_range);
  EXPECT_EQ(m.effective_range->first, -250.0);
  EXPECT_EQ(m.effective_range->second, 1550.0);
  bool warned = false;
  for (const std::string& w : f.warnings) warned = warned || w.find("'-250.0.0' read as -250") != std::string::npos;
  EXPECT_TRUE(warned);
  // A repeated x is raised to the next double: a step from 0.2 to 0.8 at 50.
  const VolumeProperty& r = find_preset(f, "Repeated", "quirks.xml");
  EXPECT_FALSE(r.effective_range) << "'0 -1' means unset";
  EXPECT_NEAR(r.tf.evaluate(49.999).a, 0.2f, 1e-4);
  EXPECT_NEAR(r.tf.evaluate(50.001).a, 0.8f, 1e-4);
  // Refused, each with a one-line reason naming the preset and the attribute.
  struct Case {
    const char* name;
    const char* reason;
  };
  for (const Case& c : {Case{"OddCount", "preset 'OddCount' attribute scalarOpacity: count 5 is not a multiple of 2"},
                        Case{"ShortCount", "preset 'ShortCount' attribute scalarOpacity: count 6 but 4 numbers follow"},
                        Case{"NotANumber", "preset 'NotANumber' attribute colorTransfer: 'abc' is not a number"},
                        Case{"NoColour", "preset 'NoColour' attribute colorTransfer: missing"}}) {
    const std::string* why = find_reason(f, c.name);
    ASSERT_NE(why, nullptr) << c.name;
    EXPECT_NE(why->find(c.reason), std::string::npos) << *why;
    EXPECT_EQ(why->find('\n'), std::string::npos);
    try {
      find_preset(f, c.name, "quirks.xml");
      ADD_FAILURE() << c.name << " should throw";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(c.reason), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(f.presets.size(), 4u);
  // A MIP preset renders as MIP, windowed over its opacity ramp.
  const VolumeProperty& mip = find_preset(f, "Mine-MIP", "quirks.xml");
  EXPECT_EQ(mip.mode, RenderMode::mip);
  EXPECT_EQ(mip.tf.value_lo(), -600);
  EXPECT_EQ(mip.tf.value_hi(), 700);
  EXPECT_THROW(find_preset(f, "Absent", "quirks.xml"), Error);
  EXPECT_THROW(parse_slicer_presets("<MRML><Other/></MRML>", "x"), Error);
  EXPECT_THROW(parse_slicer_presets("<MRML", "x"), Error);
}

TEST(SlicerPresets, ReadsSlicersJsonVolumePropertyFiles) {
  const std::string text = R"({"@schema": "https://raw.githubusercontent.com/Slicer/Slicer/main/Modules/Loadable/VolumeRendering/Resources/Schema/volume-property-schema-v1.0.0.json#",
    "volumeProperties": [
      {"effectiveRange": [0, 100], "interpolationType": "nearest",
       "components": [{"shade": true, "lighting": {"ambient": 0.3, "diffuse": 0.6, "specular": 0.4, "specularPower": 20},
         "scalarOpacity": {"points": [{"x": 0, "y": 0, "midpoint": 0.5, "sharpness": 0}, {"x": 100, "y": 0.5, "midpoint": 0.5, "sharpness": 0}]},
         "gradientOpacity": {"points": [{"x": 0, "y": 1, "midpoint": 0.5, "sharpness": 0}, {"x": 255, "y": 0.5, "midpoint": 0.5, "sharpness": 0}]},
         "rgbTransferFunction": {"points": [{"x": 0, "color": [1, 0, 0], "midpoint": 0.5, "sharpness": 0},
                                            {"x": 200, "color": [0, 0, 1], "midpoint": 0.5, "sharpness": 0.5}]}}]},
      {"name": "Broken", "components": [{"scalarOpacity": {"points": [{"x": 0, "y": 2, "midpoint": 0.5, "sharpness": 0}]},
                                         "rgbTransferFunction": {"points": [{"x": 0, "color": [1, 1, 1], "midpoint": 0.5, "sharpness": 0}]}}]}
    ]})";
  const PresetFile f = parse_slicer_volume_property_json(text, "vp.json", "vp");
  const VolumeProperty& p = find_preset(f, "vp#0", "vp.json");
  EXPECT_TRUE(p.shading.enabled);
  EXPECT_FLOAT_EQ(p.shading.specular, 0.4f);
  EXPECT_FLOAT_EQ(p.shading.shininess, 20.0f);
  EXPECT_EQ(p.interpolation, Filter::nearest);
  ASSERT_TRUE(p.effective_range);
  EXPECT_FLOAT_EQ(p.tf.evaluate(100).r, 0.5f);
  EXPECT_FLOAT_EQ(p.tf.evaluate(100).a, 0.5f);
  EXPECT_FLOAT_EQ(p.tf.gradient_factor(255), 0.5f);
  ASSERT_EQ(f.warnings.size(), 1u);  // the sharpness 0.5, read as linear
  const std::string* why = find_reason(f, "Broken");
  ASSERT_NE(why, nullptr);
  EXPECT_NE(why->find("preset 'Broken' attribute scalarOpacity: 2.000000 is outside [0, 1]"), std::string::npos) << *why;
  EXPECT_THROW(parse_slicer_volume_property_json("{\"volumeProperties\": []}", "x.json", "x"), Error);
  EXPECT_THROW(parse_slicer_volume_property_json("[", "x.json", "x"), Error);
}

// Values from the TF's top at the centre to its bottom at the edge: every value occurs.
Volume radial_ramp(double lo, double hi) {
  Volume v({32, 32, 32}, ScalarType::float32, {1, 1, 1}, {0, 0, 0});
  for (int k = 0; k < 32; ++k)
    for (int j = 0; j < 32; ++j)
      for (int i = 0; i < 32; ++i) {
        const double r = std::sqrt((i - 15.5) * (i - 15.5) + (j - 15.5) * (j - 15.5) + (k - 15.5) * (k - 15.5)) / 16;
        v.set_value(i, j, k, hi + (lo - hi) * std::min(1.0, r));
      }
  v.update_range();
  return v;
}

TEST(ClinicalPresets, CoverTheClinicalPurposesAndEachRendersAPicture) {
  const PresetFile& set = clinical_presets();
  EXPECT_TRUE(set.rejected.empty());
  EXPECT_TRUE(set.warnings.empty());
  for (const char* name : {"CT-Bone", "CT-Soft-Tissue", "CT-Lung", "CT-AAA", "CT-Cardiac", "CT-Coronary-Arteries-3",
                           "CT-Muscle", "CT-Fat", "CT-MIP", "MR-Default", "MR-Angio", "MR-T2-Brain", "MR-MIP", "X-ray"})
    EXPECT_NO_THROW(find_preset(set, name, "built-in")) << name;
  for (const VolumeProperty& p : set.presets) {
    const Volume v = radial_ramp(p.tf.value_lo(), p.tf.value_hi());
    RenderParams params;
    params.width = params.height = 48;
    params.mode = p.mode;
    params.shading = p.shading;
    params.filter = p.interpolation;
    const Image8 img = to_rgb8(render(v, p.tf, params).image);
    int lit = 0;
    for (std::uint8_t x : img.pixels) lit += x > 8;
    EXPECT_GT(lit, 100) << p.name << " rendered (almost) nothing";
  }
  EXPECT_EQ(find_preset(set, "CT-MIP", "built-in").mode, RenderMode::mip);
  EXPECT_EQ(find_preset(set, "MR-MIP", "built-in").mode, RenderMode::mip);
  EXPECT_EQ(find_preset(set, "X-ray", "built-in").mode, RenderMode::aip);
  EXPECT_FALSE(find_preset(set, "CT-Soft-Tissue", "built-in").shading.enabled);
}

TEST(ClinicalPresets, TheCliRendersAMipPresetAsTheMipImage) {
  const auto dir = test::temp_dir();
  const std::string a = (dir / "preset.png").string(), b = (dir / "mip.png").string(), tf = (dir / "ramp.json").string();
  std::ofstream(tf) << R"({"points": [{"value": -637.62, "color": [0,0,0], "opacity": 0},
                                      {"value": 700, "color": [1,1,1], "opacity": 1}]})";
  std::string out;
  const std::string scan = "--phantom shepp-logan --phantom-size 48 --size 64x64 ";
  ASSERT_EQ(test::run_cli("render " + scan + "--preset CT-MIP -o '" + a + "'", &out), 0) << out;
  EXPECT_NE(out.find("mip"), std::string::npos) << out;
  ASSERT_EQ(test::run_cli("render " + scan + "--mode mip --tf '" + tf + "' -o '" + b + "'", &out), 0) << out;
  const Image8 x = read_png(a), y = read_png(b);
  EXPECT_EQ(x.pixels, y.pixels);
  int lit = 0;
  for (std::uint8_t p : x.pixels) lit += p > 8;
  EXPECT_GT(lit, 100);
}

TEST(ClinicalPresets, CliListsPresetsAndNamesTheRefusedOnes) {
  const auto dir = test::temp_dir();
  const std::string xml = (dir / "presets.xml").string(), png = (dir / "x.png").string();
  std::ofstream(xml) << kQuirks;
  std::string out;
  ASSERT_EQ(test::run_cli("presets", &out), 0) << out;
  for (const char* name : {"ct-bone", "CT-Bone", "CT-MIP", "MR-T2-Brain", "X-ray"})
    EXPECT_NE(out.find(name), std::string::npos) << name << " in\n" << out;
  ASSERT_EQ(test::run_cli("presets --presets-file '" + xml + "'", &out), 0) << out;
  EXPECT_NE(out.find("OddCount"), std::string::npos);
  EXPECT_NE(out.find("refused"), std::string::npos);
  const std::string scan = "--phantom shepp-logan --phantom-size 32 --size 32x32 ";
  EXPECT_EQ(test::run_cli("render " + scan + "--presets-file '" + xml + "' --preset Full -o '" + png + "'", &out), 0) << out;
  EXPECT_NE(test::run_cli("render " + scan + "--presets-file '" + xml + "' --preset OddCount -o '" + png + "'", &out), 0);
  EXPECT_NE(out.find("preset 'OddCount' attribute scalarOpacity"), std::string::npos) << out;
}

}  // namespace
}  // namespace dasray
