// dasray presets: the built-in listing (text and --json) matches the library's tables, a
// --presets-file (Slicer presets.xml or JSON volume property) is listed with its refused
// presets and repairs, and files it cannot use give one line and exit 1.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "dasray/names.h"
#include "dasray/transfer_function.h"
#include "dasray/volume_property.h"
#include "io_test_support.h"
#include "test_support.h"

namespace dasray {
namespace {

namespace fs = std::filesystem;
using test::run_cli;

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

nlohmann::json presets_json(const std::string& args) {
  std::string text;
  EXPECT_EQ(run_cli("presets " + args + " --json", &text), 0) << text;
  return nlohmann::json::parse(text, nullptr, false);
}

constexpr const char* kXml = R"(<MRML>
  <VolumeProperty name="Shaded" scalarOpacity="4 0 0 100 0.5" gradientOpacity="4 0 1 255 0.5" colorTransfer="8 0 1 0 0 200 0 0 1"
    shade="1" ambient="0.3" diffuse="0.6" specular="0.4" specularPower="20" interpolation="1" effectiveRange="0 100"/>
  <VolumeProperty name="Junk" scalarOpacity="4 -1000 0 1000 1" colorTransfer="4 0 1 1 1" effectiveRange="-250.0.0 1550.0"/>
  <VolumeProperty name="OddCount" scalarOpacity="5 0 0 100 1 7" colorTransfer="4 0 1 1 1"/>
</MRML>
)";

TEST(CliPresets, BuiltInJsonIsTheLibrarysTables) {
  const nlohmann::json j = presets_json("");
  ASSERT_TRUE(j.is_object()) << j;
  EXPECT_EQ(j["source"], "built-in");
  EXPECT_EQ(j["transfer_functions"].get<std::vector<std::string>>(), preset_names());
  const PresetFile& set = clinical_presets();
  ASSERT_EQ(j["presets"].size(), set.presets.size());
  for (std::size_t i = 0; i < set.presets.size(); ++i) {
    const nlohmann::json& p = j["presets"][i];
    const VolumeProperty& v = set.presets[i];
    EXPECT_EQ(p["name"], v.name);
    EXPECT_EQ(p["mode"], render_mode_name(v.mode));
    EXPECT_EQ(p["shade"], v.shading.enabled);
    EXPECT_EQ(p["value_range"][0].get<double>(), v.tf.value_lo()) << v.name;
    EXPECT_EQ(p["value_range"][1].get<double>(), v.tf.value_hi()) << v.name;
    EXPECT_EQ(p["points"], v.tf.points().size()) << v.name;
  }
  const auto mip = std::find_if(j["presets"].begin(), j["presets"].end(), [](const auto& p) { return p["name"] == "CT-MIP"; });
  ASSERT_NE(mip, j["presets"].end());
  EXPECT_EQ((*mip)["mode"], "mip");
  EXPECT_TRUE(j["rejected"].empty());
}

TEST(CliPresets, BuiltInTextNamesEveryTransferFunctionAndPreset) {
  std::string text;
  ASSERT_EQ(run_cli("presets", &text), 0) << text;
  EXPECT_TRUE(text.starts_with("transfer functions (colour and opacity only):\n")) << text;
  for (const std::string& name : preset_names()) EXPECT_NE(text.find(" " + name), std::string::npos) << name;
  for (const VolumeProperty& p : clinical_presets().presets)
    EXPECT_NE(text.find("  " + p.name + " "), std::string::npos) << p.name;
  EXPECT_EQ(text.find("refused"), std::string::npos) << text;
}

TEST(CliPresets, AFileIsListedWithItsRefusedPresetsAndRepairs) {
  const fs::path dir = test::temp_dir();
  test::write_file(dir / "mine.xml", kXml);
  const nlohmann::json j = presets_json("--presets-file " + q(dir / "mine.xml"));
  ASSERT_TRUE(j.is_object()) << j;
  EXPECT_EQ(j["source"], (dir / "mine.xml").string());
  EXPECT_FALSE(j.contains("transfer_functions"));
  ASSERT_EQ(j["presets"].size(), 2u) << j;
  const nlohmann::json& shaded = j["presets"][0];
  EXPECT_EQ(shaded["name"], "Shaded");
  EXPECT_EQ(shaded["shade"], true);
  EXPECT_DOUBLE_EQ(shaded["specular_power"].get<double>(), 20);
  EXPECT_EQ(shaded["gradient_opacity"], true);
  EXPECT_EQ(shaded["effective_range"], nlohmann::json({0.0, 100.0}));
  EXPECT_EQ(shaded["value_range"], nlohmann::json({0.0, 200.0}));
  EXPECT_EQ(j["presets"][1]["name"], "Junk");
  EXPECT_EQ(j["presets"][1]["gradient_opacity"], false);
  ASSERT_EQ(j["rejected"].size(), 1u);
  EXPECT_EQ(j["rejected"][0]["name"], "OddCount");
  EXPECT_NE(j["rejected"][0]["reason"].get<std::string>().find("scalarOpacity"), std::string::npos);
  ASSERT_EQ(j["warnings"].size(), 1u) << j;
  EXPECT_NE(j["warnings"][0].get<std::string>().find("-250.0.0"), std::string::npos) << j;

  std::string text;
  ASSERT_EQ(run_cli("presets --presets-file " + q(dir / "mine.xml"), &text), 0) << text;
  EXPECT_TRUE(text.starts_with((dir / "mine.xml").string() + ":\n")) << text;
  EXPECT_NE(text.find("gradient opacity"), std::string::npos) << text;
  EXPECT_NE(text.find("OddCount"), std::string::npos) << text;
  EXPECT_NE(text.find("refused: "), std::string::npos) << text;
  EXPECT_NE(text.find("repaired: "), std::string::npos) << text;
  EXPECT_EQ(text.find("transfer functions"), std::string::npos) << text;
}

TEST(CliPresets, ASlicerJsonVolumePropertyIsListedUnderItsFileName) {
  const fs::path dir = test::temp_dir();
  test::write_file(dir / "bone.json", R"({"volumeProperties": [{"components": [{
      "scalarOpacity": {"points": [{"x": 100, "y": 0, "midpoint": 0.5, "sharpness": 0}, {"x": 900, "y": 1, "midpoint": 0.5, "sharpness": 0}]},
      "rgbTransferFunction": {"points": [{"x": 100, "color": [1, 1, 1], "midpoint": 0.5, "sharpness": 0}]}}]}]})");
  const nlohmann::json j = presets_json("--presets-file " + q(dir / "bone.json"));
  ASSERT_EQ(j["presets"].size(), 1u) << j;
  EXPECT_EQ(j["presets"][0]["name"], "bone");
  EXPECT_EQ(j["presets"][0]["value_range"], nlohmann::json({100.0, 900.0}));
}

TEST(CliPresets, FilesItCannotUseGiveOneLineAndExitOne) {
  const fs::path dir = test::temp_dir();
  test::write_file(dir / "broken.xml", "<MRML><VolumeProperty name=\"x\"");
  test::write_file(dir / "other.xml", "<MRML><Other/></MRML>");
  test::write_file(dir / "broken.json", "{\"volumeProperties\": [");
  test::write_file(dir / "empty.json", "{\"volumeProperties\": []}");
  const std::pair<std::string, std::string> cases[] = {
      {"missing.xml", "missing.xml: cannot open for reading"},
      {"broken.xml", "broken.xml: not valid XML"},
      {"other.xml", "other.xml: no <VolumeProperty> elements under the root element"},
      {"broken.json", "broken.json: not valid JSON"},
      {"empty.json", "empty.json: expected an object with a non-empty 'volumeProperties' array"},
  };
  for (const auto& [name, expect] : cases)
    for (const std::string json : {"", " --json"}) {
      std::string text;
      EXPECT_EQ(run_cli("presets --presets-file " + q(dir / name) + json, &text), 1) << name << "\n" << text;
      EXPECT_NE(text.find(expect), std::string::npos) << name << "\n" << text;
      EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1) << name << "\n" << text;
    }
  std::string text;
  EXPECT_EQ(run_cli("presets --presets-file", &text), 2) << text;
  EXPECT_EQ(run_cli("presets --no-such-option", &text), 2) << text;
}

}  // namespace
}  // namespace dasray
