// dasray render --labels and dasray slice --labels, end to end through the CLI: a label map on
// its own grid (coarser, shifted) with an ITK-SNAP colour table.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "dasray/image.h"
#include "dasray/io.h"
#include "dasray/phantom.h"
#include "test_support.h"

namespace dasray {
namespace {

using test::run_cli;

struct LabelFiles {
  std::filesystem::path dir = test::temp_dir(), labels = dir / "labels.nrrd", colours = dir / "labels.txt";
  std::string scan = "--phantom sphere --phantom-size 48";

  LabelFiles() {
    // The phantom's grid, read back from the library: the labels lie on a 2 mm grid shifted by
    // 1 mm, a sphere of radius 7 mm around the world point (30, 24, 24) + the phantom's origin.
    const Volume phantom = make_phantom("sphere", 48);
    const Vec3 o = phantom.origin_mm(), centre = o + Vec3{30, 24, 24};
    Volume v({26, 26, 26}, ScalarType::uint8, {2, 2, 2}, o - Vec3{1, 1, 1});
    for (std::int64_t k = 0; k < 26; ++k)
      for (std::int64_t j = 0; j < 26; ++j)
        for (std::int64_t i = 0; i < 26; ++i)
          v.set_value(i, j, k, length(v.origin_mm() + Vec3{2.0 * i, 2.0 * j, 2.0 * k} - centre) <= 7 ? 3 : 0);
    v.update_range();
    write_nrrd(labels, v);
    std::ofstream(colours) << "# ITK-SnAP Label Description File\n"
                              "    0     0    0    0        0  0  0    \"Clear Label\"\n"
                              "    3    20   60  255        1  1  1    \"Lesion\"\n";
  }
  std::string label_args() const { return " --labels '" + labels.string() + "' --label-colors '" + colours.string() + "'"; }
};

int count_blue(const Image8& img) {
  int n = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x)
      n += img.at(x, y, 2) > img.at(x, y, 0) + 60 && img.at(x, y, 2) > img.at(x, y, 1) + 40;
  return n;
}

TEST(CliLabels, RenderDrawsTheLabelAloneAndFused) {
  const LabelFiles f;
  const auto alone = f.dir / "alone.png", fused = f.dir / "fused.png";
  std::string text;
  ASSERT_EQ(0, run_cli("render " + f.scan + f.label_args() + " --labels-only --ortho --size 64x64 -o '" +
                           alone.string() + "'", &text))
      << text;
  EXPECT_NE(text.find("3 Lesion"), std::string::npos) << text;
  const Image8 a = read_png(alone);
  EXPECT_GT(count_blue(a), 60);
  // Off the label: black (the scan is hidden).
  EXPECT_EQ(a.at(2, 2, 0) + a.at(2, 2, 1) + a.at(2, 2, 2), 0);
  ASSERT_EQ(0, run_cli("render " + f.scan + f.label_args() + " --ortho --size 64x64 -o '" + fused.string() + "'", &text))
      << text;
  EXPECT_GT(read_png(fused).pixels.size(), 0u);
}

TEST(CliLabels, SliceOverlaysTheLabel) {
  const LabelFiles f;
  const auto out = f.dir / "slice.png";
  std::string text;
  ASSERT_EQ(0, run_cli("slice " + f.scan + f.label_args() + " --plane axial --position 24 -o '" + out.string() + "'",
                       &text))
      << text;
  const Image8 s = read_png(out);
  ASSERT_EQ(s.channels, 3);
  EXPECT_GT(count_blue(s), 40);
}

TEST(CliLabels, BadInputIsOneLineAndNoOutput) {
  const LabelFiles f;
  const auto out = f.dir / "bad.png", bad = f.dir / "bad.ctbl";
  std::ofstream(bad) << "1 tissue 128 174\n";
  std::string text;
  EXPECT_NE(0, run_cli("render " + f.scan + " --labels '" + f.labels.string() + "' --label-colors '" + bad.string() +
                           "' -o '" + out.string() + "'",
                       &text));
  EXPECT_NE(text.find("bad.ctbl:1: fields"), std::string::npos) << text;
  EXPECT_FALSE(std::filesystem::exists(out));
  EXPECT_NE(0, run_cli("render " + f.scan + f.label_args() + " --mode mip -o '" + out.string() + "'", &text));
  EXPECT_NE(text.find("fixed"), std::string::npos) << text;
  EXPECT_FALSE(std::filesystem::exists(out));
  EXPECT_NE(0, run_cli("render " + f.scan + " --labels-only -o '" + out.string() + "'", &text));
  EXPECT_NE(text.find("--labels-only needs --labels"), std::string::npos) << text;
}

}  // namespace
}  // namespace dasray
