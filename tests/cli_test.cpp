// The dasray command line: usage errors exit 2, runtime errors exit 1 with no partial output.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "dasray/image.h"
#include "test_support.h"

using dasray::test::run_cli;
namespace fs = std::filesystem;

TEST(Cli, RendersThePhantomAndReportsJson) {
  const fs::path out = dasray::test::temp_dir() / "p.png";
  std::string text;
  ASSERT_EQ(0, run_cli("render --phantom shepp-logan --phantom-size 48 --size 64x48 --json -o '" + out.string() + "'",
                       &text))
      << text;
  const auto j = nlohmann::json::parse(text);
  for (const char* key : {"rays", "samples", "samples_per_ray", "terminated_early", "times_ms"})
    EXPECT_TRUE(j.contains(key)) << key;
  for (const char* key : {"preprocess", "sampling", "drawing", "total"}) EXPECT_TRUE(j["times_ms"].contains(key)) << key;
  EXPECT_GT(j["rays"].get<long>(), 0);
  const dasray::Image8 image = dasray::read_png(out);
  EXPECT_EQ(image.width, 64);
  EXPECT_EQ(image.height, 48);
}

TEST(Cli, BadArgumentsExitTwoWithAMessage) {
  std::string text;
  EXPECT_EQ(2, run_cli("render --phantom shepp-logan --mode sideways", &text));
  EXPECT_NE(text.find("sideways"), std::string::npos) << text;
  EXPECT_EQ(2, run_cli("render --phantom shepp-logan --size 12by5", &text));
  EXPECT_NE(text.find("--size"), std::string::npos) << text;
  EXPECT_EQ(2, run_cli("render", &text));  // neither file nor phantom
  EXPECT_EQ(2, run_cli("frobnicate", &text));
  EXPECT_EQ(2, run_cli("render --phantom shepp-logan --preset ct-purple", &text));
  EXPECT_NE(text.find("ct-purple"), std::string::npos) << text;
}

TEST(Cli, HelpExitsZero) {
  std::string text;
  EXPECT_EQ(0, run_cli("render --help", &text));
  EXPECT_NE(text.find("--azimuth"), std::string::npos);
}

TEST(Cli, UnwritableOutputExitsOneAndLeavesNoFile) {
  const fs::path dir = dasray::test::temp_dir();
  const fs::path out = dir / "no_such_folder" / "x.png";
  std::string text;
  EXPECT_EQ(1, run_cli("render --phantom sphere --phantom-size 16 --size 16x16 -o '" + out.string() + "'", &text));
  EXPECT_NE(text.find("x.png"), std::string::npos) << text;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_TRUE(fs::is_empty(dir));
}

TEST(Cli, MissingInputFileExitsOne) {
  std::string text;
  EXPECT_EQ(1, run_cli("render /nonexistent/scan.nrrd -o /tmp/never.png", &text));
  EXPECT_NE(text.find("scan.nrrd"), std::string::npos) << text;
  EXPECT_EQ(1, run_cli("info /nonexistent/scan.mhd", &text));
}

TEST(Cli, InfoDescribesAPhantom) {
  std::string text;
  ASSERT_EQ(0, run_cli("info --phantom shepp-logan --phantom-size 32 --json", &text)) << text;
  const auto j = nlohmann::json::parse(text);
  EXPECT_EQ(j["dims"][0].get<int>(), 32);
  EXPECT_EQ(j["type"].get<std::string>(), "int16");
  EXPECT_DOUBLE_EQ(j["min"].get<double>(), -1000.0);
}
