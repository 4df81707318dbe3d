// The command line on real DICOM series (../shared/data): dasray info lists the series of a
// folder, --series picks one, --allow-irregular-spacing accepts a gap; DICOM options on other
// input are usage errors. Skips with a message where ../shared/data is absent.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "dasray/image.h"
#include "test_support.h"

namespace {

namespace fs = std::filesystem;
using dasray::test::run_cli;

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

fs::path brain_series(const fs::path& data) { return data / "dicom_mr_brain_tcia_vsseg" / "series"; }
fs::path forearm(const fs::path& data) { return data / "dicom_mr_forearm_tcia_cptac_sar"; }

// Copies brain slices 1-0NN.dcm (NN from the list) into `dir`.
void copy_brain_slices(const fs::path& data, const fs::path& dir, std::initializer_list<int> numbers) {
  fs::create_directories(dir);
  for (int n : numbers) {
    const std::string name = "1-0" + std::to_string(n) + ".dcm";
    fs::copy_file(brain_series(data) / name, dir / name);
  }
}

// `dasray info ARGS --json`; warnings (stderr, merged by run_cli) come before the JSON object.
nlohmann::json info_json(const std::string& args) {
  std::string text;
  EXPECT_EQ(0, run_cli("info " + args + " --json", &text)) << text;
  const std::size_t start = text.starts_with("{") ? 0 : text.find("\n{");
  return nlohmann::json::parse(start == std::string::npos ? text : text.substr(start), nullptr, false);
}

TEST(CliMedical, InfoListsTheSeriesOfARealFolderThenDescribesIt) {
  DASRAY_REQUIRE_SHARED_DATA(data);
  std::string text;
  ASSERT_EQ(0, run_cli("info " + q(brain_series(data)), &text)) << text;
  EXPECT_NE(text.find("1 DICOM series"), std::string::npos) << text;
  EXPECT_NE(text.find("t1_mpr_tra_gk_v4"), std::string::npos) << text;
  EXPECT_NE(text.find("24 slices  512 x 512 x 24"), std::string::npos) << text;
  EXPECT_NE(text.find("window   center 606  width 1168"), std::string::npos) << text;

  const nlohmann::json j = info_json(q(brain_series(data)));
  ASSERT_TRUE(j.contains("series")) << j.dump();
  ASSERT_EQ(j["series"].size(), 1u);
  const nlohmann::json& s = j["series"][0];
  EXPECT_EQ(s["modality"], "MR");
  EXPECT_EQ(s["slices"], 24);
  EXPECT_EQ(s["dims"], nlohmann::json({512, 512, 24}));
  EXPECT_EQ(j["series_uid"], s["uid"]);
  EXPECT_EQ(j["dims"], nlohmann::json({512, 512, 24}));
  EXPECT_NEAR(j["spacing_mm"][2].get<double>(), 1.5, 1e-3);
  EXPECT_EQ(j["default_window"]["center"], 606);
}

TEST(CliMedical, SeriesChoosesAmongMixedSeriesInOneFolder) {
  DASRAY_REQUIRE_SHARED_DATA(data);
  const fs::path dir = dasray::test::temp_dir() / "mixed";
  copy_brain_slices(data, dir / "brain", {49, 50, 51, 52, 53});
  for (const char* name : {"1-1.dcm", "1-2.dcm", "1-3.dcm"}) {
    fs::create_directories(dir / "arm");
    fs::copy_file(forearm(data) / name, dir / "arm" / name);
  }
  const std::string arm_uid = info_json(q(forearm(data)))["series_uid"].get<std::string>();
  const std::string brain_uid = info_json(q(brain_series(data)))["series_uid"].get<std::string>();
  ASSERT_FALSE(arm_uid.empty());
  ASSERT_NE(arm_uid, brain_uid);

  // Default: the series with the most slices (5 brain slices over 3 forearm ones), marked '*'.
  std::string text;
  ASSERT_EQ(0, run_cli("info " + q(dir), &text)) << text;
  EXPECT_NE(text.find("2 DICOM series"), std::string::npos) << text;
  EXPECT_NE(text.find("* " + brain_uid), std::string::npos) << text;
  EXPECT_NE(text.find("  " + arm_uid + "  MR  'AX SCOUT'  3 slices  512 x 512 x 3"), std::string::npos) << text;
  nlohmann::json j = info_json(q(dir));
  ASSERT_EQ(j["series"].size(), 2u);
  EXPECT_EQ(j["series_uid"], brain_uid);
  EXPECT_EQ(j["dims"][2], 5);

  // --series picks the other one, for info and render.
  ASSERT_EQ(0, run_cli("info " + q(dir) + " --series " + arm_uid, &text)) << text;
  EXPECT_NE(text.find("* " + arm_uid), std::string::npos) << text;
  j = info_json(q(dir) + " --series " + arm_uid);
  EXPECT_EQ(j["series_uid"], arm_uid);
  EXPECT_EQ(j["description"], "AX SCOUT");
  EXPECT_EQ(j["dims"], nlohmann::json({512, 512, 3}));
  EXPECT_NEAR(j["spacing_mm"][2].get<double>(), 12.0, 1e-3);
  const fs::path png = dir.parent_path() / "arm.png";
  ASSERT_EQ(0, run_cli("render " + q(dir) + " --series " + arm_uid + " --size 48x48 -o " + q(png), &text)) << text;
  EXPECT_EQ(dasray::read_png(png).width, 48);

  // An unknown UID is a usage error naming the series that are there.
  EXPECT_EQ(2, run_cli("render " + q(dir) + " --series 1.2.3.4.5 --size 16x16 -o " + q(dir.parent_path() / "no.png"),
                       &text));
  EXPECT_NE(text.find("1.2.3.4.5"), std::string::npos) << text;
  EXPECT_NE(text.find(arm_uid), std::string::npos) << text;
  EXPECT_FALSE(fs::exists(dir.parent_path() / "no.png"));
  EXPECT_EQ(2, run_cli("info " + q(dir) + " --series 1.2.3.4.5", &text));
}

TEST(CliMedical, AGapInTheSeriesIsRefusedUnlessIrregularSpacingIsAllowed) {
  DASRAY_REQUIRE_SHARED_DATA(data);
  const fs::path dir = dasray::test::temp_dir() / "gap";
  copy_brain_slices(data, dir, {49, 50, 52});  // 51 missing: steps 1.5 and 3 mm
  std::string text;
  EXPECT_EQ(1, run_cli("info " + q(dir), &text));
  EXPECT_NE(text.find("--allow-irregular-spacing"), std::string::npos) << text;
  EXPECT_EQ(text.find("allow_irregular_spacing"), std::string::npos) << text;  // the CLI's spelling

  ASSERT_EQ(0, run_cli("info " + q(dir) + " --allow-irregular-spacing", &text)) << text;
  EXPECT_NE(text.find("dasray: warning:"), std::string::npos) << text;
  const nlohmann::json j = info_json(q(dir) + " --allow-irregular-spacing");
  EXPECT_EQ(j["dims"][2], 3);
  EXPECT_NEAR(j["spacing_mm"][2].get<double>(), 2.25, 1e-3);  // the mean step
  EXPECT_FALSE(j["warnings"].empty());
  const fs::path png = dir.parent_path() / "gap.png";
  EXPECT_EQ(0, run_cli("render " + q(dir) + " --allow-irregular-spacing --size 32x32 -o " + q(png), &text)) << text;
}

TEST(CliMedical, DicomOptionsOnOtherInputAreUsageErrors) {
  std::string text;
  EXPECT_EQ(2, run_cli("info --phantom sphere --phantom-size 8 --series 1.2.3", &text));
  EXPECT_NE(text.find("--series applies to DICOM input only"), std::string::npos) << text;
  EXPECT_EQ(2, run_cli("render --phantom sphere --phantom-size 8 --allow-irregular-spacing -o /tmp/never.png", &text));
  EXPECT_NE(text.find("--allow-irregular-spacing applies to DICOM input only"), std::string::npos) << text;
  EXPECT_FALSE(fs::exists("/tmp/never.png"));
  EXPECT_EQ(0, run_cli("info --help", &text));
  EXPECT_NE(text.find("--series"), std::string::npos) << text;
  EXPECT_NE(text.find("--allow-irregular-spacing"), std::string::npos) << text;
}

TEST(CliMedical, AFolderWithoutDicomIsAOneLineError) {
  const fs::path dir = dasray::test::temp_dir();
  std::string text;
  EXPECT_EQ(1, run_cli("info " + q(dir), &text));
  EXPECT_NE(text.find("no DICOM image found"), std::string::npos) << text;
  EXPECT_EQ(text.find('\n'), text.size() - 1) << text;
}

}  // namespace
