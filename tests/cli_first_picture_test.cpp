// `dasray render` with no options: the default printed, warnings for empty images, the rough
// edges of issue 15, the orientation round trip, and the first-picture floors on every shared scan.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "dasray/image.h"
#include "dasray/io.h"
#include "dasray/volume.h"
#include "test_support.h"

using dasray::test::run_cli;
namespace fs = std::filesystem;

namespace {

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

struct Figures {
  double span = 0, brightness = 0, saturated_percent = 0;
};

// Foreground: luminance >= 10 of 255. Span: its bounding box over the frame's larger side.
Figures figures_of(const fs::path& png) {
  const dasray::Image8 image = dasray::read_png(png);
  int x0 = image.width, x1 = -1, y0 = image.height, y1 = -1;
  double sum = 0;
  long n = 0, saturated = 0;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      const std::uint8_t* p = &image.pixels[(std::size_t(y) * image.width + x) * image.channels];
      const double l = image.channels >= 3 ? 0.299 * p[0] + 0.587 * p[1] + 0.114 * p[2] : p[0];
      if (l < 10) continue;
      ++n;
      sum += l;
      saturated += l >= 254;
      x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
    }
  Figures f;
  if (n == 0) return f;
  f.span = double(std::max(x1 - x0 + 1, y1 - y0 + 1)) / std::max(image.width, image.height);
  f.brightness = sum / double(n);
  f.saturated_percent = 100.0 * double(saturated) / double(n);
  return f;
}

// An 8-bit "chest" (0..255, no units) and an MR-like uint16 head: background noise, a bright
// shell (skin/fat), a mid-grey interior, as scanners without Hounsfield units give.
fs::path write_synthetic(const fs::path& dir, const std::string& name, dasray::ScalarType type, double scale) {
  const int n = 48;
  dasray::Volume v({n, n, n}, type, {1, 1, 1});
  const double c = (n - 1) / 2.0;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const double r = std::sqrt((i - c) * (i - c) + 1.4 * (j - c) * (j - c) + (k - c) * (k - c) * 0.8);
        double value = ((i * 7 + j * 13 + k * 29) % 17) * 1.0;  // background noise 0..16
        if (r < 20) value = 120 + (i + j + k) % 9;
        if (r < 17) value = 70 + (i * 3 + k) % 11;
        v.set_value(i, j, k, value * scale);
      }
  v.update_range();
  const fs::path path = dir / (name + ".nrrd");
  dasray::write_nrrd(path, v);
  return path;
}

void expect_good_first_picture(const fs::path& input, const std::string& label) {
  const fs::path dir = dasray::test::temp_dir();
  for (const char* mode : {"fixed", "mip", "das-iso"}) {
    const fs::path out = dir / (std::string(mode) + ".png");
    std::string text;
    ASSERT_EQ(0, run_cli("render " + q(input) + " --mode " + mode + " --size 128x128 -o " + q(out), &text)) << text;
    const Figures f = figures_of(out);
    std::printf("[first picture] %-28s %-8s span %3.0f %%  brightness %5.1f  saturated %4.1f %%\n", label.c_str(), mode,
                100 * f.span, f.brightness, f.saturated_percent);
    EXPECT_GE(f.span, 0.70) << label << " " << mode << ": " << text;
    EXPECT_GE(f.brightness, 70) << label << " " << mode << ": " << text;
    EXPECT_LT(f.saturated_percent, 5) << label << " " << mode << ": " << text;
  }
}

}  // namespace

TEST(CliFirstPicture, PrintsTheChosenDefault) {
  std::string text;
  const fs::path out = dasray::test::temp_dir() / "p.png";
  ASSERT_EQ(0, run_cli("render --phantom shepp-logan --phantom-size 32 --size 32x32 -o " + q(out), &text)) << text;
  EXPECT_NE(text.find("dasray: CT in HU: preset ct-bone"), std::string::npos) << text;
}

TEST(CliFirstPicture, SyntheticMrAndEightBitScansLookRight) {
  const fs::path dir = dasray::test::temp_dir();
  expect_good_first_picture(write_synthetic(dir, "mr_like", dasray::ScalarType::uint16, 9.5), "synthetic MR uint16");
  expect_good_first_picture(write_synthetic(dir, "ct_8bit", dasray::ScalarType::uint8, 1.0), "synthetic 8-bit");
}

TEST(CliFirstPicture, EmptyImagesWarnAndStrictExitsOne) {
  const fs::path dir = dasray::test::temp_dir();
  const fs::path input = write_synthetic(dir, "ct_8bit", dasray::ScalarType::uint8, 1.0);
  const fs::path out = dir / "e.png";
  std::string text;
  // ct-lung on 0..255 data: -950..-450 HU is outside the data.
  ASSERT_EQ(0, run_cli("render " + q(input) + " --preset ct-lung --size 32x32 -o " + q(out), &text)) << text;
  EXPECT_NE(text.find("warning: the image is empty: the transfer function 'ct-lung' is opaque only over -950..-450"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("data range is 0..128"), std::string::npos) << text;
  EXPECT_TRUE(fs::exists(out));
  EXPECT_EQ(1, run_cli("render " + q(input) + " --preset ct-lung --strict --size 32x32 -o " + q(out), &text));
  EXPECT_NE(text.find("--strict"), std::string::npos) << text;
  EXPECT_EQ(1, run_cli("render " + q(input) + " --crop 60,70,0,47,0,47 --strict --size 32x32 -o " + q(out), &text));
  EXPECT_NE(text.find("crop box 60,70,0,47,0,47 keeps no voxel"), std::string::npos) << text;
  EXPECT_EQ(1, run_cli("render " + q(input) + " --clip 1,0,0,-500 --strict --size 32x32 -o " + q(out), &text));
  EXPECT_NE(text.find("clip plane removes the whole volume"), std::string::npos) << text;
  EXPECT_EQ(1, run_cli("render " + q(input) + " --mode iso --iso 900 --strict --size 32x32 -o " + q(out), &text));
  EXPECT_NE(text.find("isovalue 900 is outside the data range 0..128"), std::string::npos) << text;
  // A picture with something in it: no warning, exit 0 even with --strict.
  EXPECT_EQ(0, run_cli("render " + q(input) + " --strict --size 32x32 -o " + q(out), &text)) << text;
  EXPECT_EQ(text.find("warning"), std::string::npos) << text;
}

TEST(CliFirstPicture, RoughEdges) {
  const fs::path dir = dasray::test::temp_dir();
  const fs::path input = write_synthetic(dir, "v", dasray::ScalarType::uint8, 1.0);
  std::string text;
  // -o naming a folder fails before the render, exit 1, naming it.
  EXPECT_EQ(1, run_cli("render " + q(input) + " -o " + q(dir), &text));
  EXPECT_NE(text.find("is a directory"), std::string::npos) << text;
  EXPECT_EQ(text.find("rays"), std::string::npos) << text;  // no render happened
  // --help states the default output.
  ASSERT_EQ(0, run_cli("render --help", &text));
  EXPECT_NE(text.find("default: ./dasray.png"), std::string::npos);
  // Integers are echoed as integers.
  EXPECT_EQ(2, run_cli("render " + q(input) + " --crop 50,10,0,1,0,1 -o " + q(dir / "x.png"), &text));
  EXPECT_NE(text.find("got 50, 10"), std::string::npos) << text;
  // A raw file without a layout.
  const fs::path raw = dir / "scan.raw";
  std::ofstream(raw) << std::string(64, '\0');
  EXPECT_EQ(2, run_cli("render " + q(raw) + " -o " + q(dir / "x.png"), &text));
  EXPECT_NE(text.find("needs --dims X,Y,Z and --type"), std::string::npos) << text;
  // --dims for a file with a header.
  EXPECT_EQ(2, run_cli("render " + q(input) + " --dims 4,4,4 -o " + q(dir / "x.png"), &text));
  EXPECT_NE(text.find("apply to raw input only"), std::string::npos) << text;
  EXPECT_FALSE(fs::exists(dir / "x.png"));
}

TEST(CliFirstPicture, InfoPrintsTheDirectionAndSaysWhenItGuesses) {
  const fs::path dir = dasray::test::temp_dir();
  const fs::path raw = dir / "m.raw";
  std::ofstream(raw, std::ios::binary) << std::string(4 * 4 * 4, '\1');
  std::string text;
  ASSERT_EQ(0, run_cli("info " + q(raw) + " --dims 4,4,4 --type uint8", &text)) << text;
  EXPECT_NE(text.find("orientation LPS"), std::string::npos) << text;
  EXPECT_NE(text.find("no orientation in header: assuming LPS, +z superior"), std::string::npos) << text;
  ASSERT_EQ(0, run_cli("info " + q(raw) + " --dims 4,4,4 --type uint8 --orientation RAS", &text)) << text;
  EXPECT_NE(text.find("direction  [-1 0 0; 0 -1 0; 0 0 1]  orientation RAS"), std::string::npos) << text;
  EXPECT_EQ(text.find("no orientation in header"), std::string::npos) << text;
  EXPECT_EQ(2, run_cli("info " + q(raw) + " --dims 4,4,4 --type uint8 --orientation RLS", &text));
  EXPECT_NE(text.find("'RLS'"), std::string::npos) << text;
}

// A phantom with a marker at the patient's left-superior corner, stored with RAS-like axes
// (i to the right, j posterior, k inferior: "RPI"). Written without orientation (raw) and read with
// --orientation RPI, or with --flip, it renders exactly like the oriented original.
TEST(CliFirstPicture, OrientationAndFlipRoundTrip) {
  const fs::path dir = dasray::test::temp_dir();
  const int n = 24;
  dasray::Volume v({n, n, n}, dasray::ScalarType::uint8, {1, 1, 1});
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const double r = std::hypot(i - 11.5, j - 11.5, k - 11.5);
        // i runs to the right, so the patient's left is small i; k runs inferior, so superior is small k.
        const bool marker = i < 6 && k < 6 && j > 8 && j < 16;
        v.set_value(i, j, k, marker ? 250 : (r < 9 ? 120 : 0));
      }
  v.update_range();
  const fs::path raw = dir / "plain.raw";
  {
    std::ofstream out(raw, std::ios::binary);
    out.write(reinterpret_cast<const char*>(v.bytes().data()), std::streamsize(v.bytes().size()));
  }
  // The oriented original: the same voxels with direction RPI about the same centre.
  dasray::Volume oriented = v;
  dasray::Mat3 rpi{};
  rpi.m[0][0] = -1, rpi.m[1][1] = 1, rpi.m[2][2] = -1;
  oriented.set_direction(rpi);
  const dasray::Vec3 centre{11.5, 11.5, 11.5};
  oriented.set_origin_mm(centre - rpi * centre);
  const fs::path nrrd = dir / "oriented.nrrd";
  dasray::write_nrrd(nrrd, oriented);
  const std::string opts = " --size 48x48 --preset gray --azimuth 20 --elevation 10 --fit box";
  const std::string layout = " --dims 24,24,24 --type uint8";
  std::string text;
  ASSERT_EQ(0, run_cli("render " + q(nrrd) + opts + " -o " + q(dir / "a.png"), &text)) << text;
  ASSERT_EQ(0, run_cli("render " + q(raw) + layout + " --orientation RPI" + opts + " -o " + q(dir / "b.png"), &text))
      << text;
  ASSERT_EQ(0, run_cli("render " + q(raw) + layout + " --flip x --flip z" + opts + " -o " + q(dir / "c.png"), &text))
      << text;
  ASSERT_EQ(0, run_cli("render " + q(raw) + layout + opts + " -o " + q(dir / "d.png"), &text)) << text;
  EXPECT_NE(text.find("no orientation in header: assuming LPS, +z superior"), std::string::npos) << text;
  EXPECT_EQ(slurp(dir / "a.png"), slurp(dir / "b.png"));
  EXPECT_EQ(slurp(dir / "a.png"), slurp(dir / "c.png"));
  EXPECT_NE(slurp(dir / "a.png"), slurp(dir / "d.png"));  // unoriented: the marker is elsewhere
}

TEST(CliFirstPicture, CompareJsonWritesNonFiniteValuesAsNullWithAFlag) {
  const fs::path dir = dasray::test::temp_dir();
  const fs::path a = dir / "a.png";
  std::string text;
  ASSERT_EQ(0, run_cli("render --phantom sphere --phantom-size 16 --size 16x16 -o " + q(a), &text)) << text;
  ASSERT_EQ(0, run_cli("compare " + q(a) + " " + q(a) + " --json --metrics psnr,mse", &text)) << text;
  EXPECT_NE(text.find("\"psnr\":null"), std::string::npos) << text;
  EXPECT_NE(text.find("\"nonfinite\":{\"psnr\":\"inf\"}"), std::string::npos) << text;
  EXPECT_NE(text.find("\"mse\":0"), std::string::npos) << text;
}

TEST(CliFirstPicture, EverySharedScanGivesAGoodFirstPicture) {
  DASRAY_REQUIRE_SHARED_DATA(data);
  const std::pair<const char*, const char*> scans[] = {
      {"cranium (CT HU)", "ct_head_invesalius_0051/ct0051.nhdr"},
      {"cthead", "ct_head_stanford_cthead/cthead.nhdr"},
      {"headsq", "ct_head_vtk_headsq/slices/quarter.nhdr"},
      {"LIDC2 8-bit chest", "ct_chest_lidc2/LIDC2.mha"},
      {"tooth", "ct_tooth/tooth.nrrd"},
      {"HeadMRVolume", "mri_head_vtk_headmrvolume/HeadMRVolume.mhd"},
      {"colin27 ch2", "mri_head_colin27_ch2/ch2.nii.gz"},
      {"DICOM MR brain", "dicom_mr_brain_tcia_vsseg/series"},
      {"DICOM MR forearm", "dicom_mr_forearm_tcia_cptac_sar"},
      {"aneurism", "scivis_aneurism/derived/aneurism.nhdr"},
      {"engine", "scivis_engine/derived/engine.nhdr"},
      {"bonsai", "scivis_bonsai/derived/bonsai.nhdr"},
      {"neghip", "scivis_neghip/derived/neghip.nhdr"},
  };
  for (const auto& [label, rel] : scans) {
    if (!fs::exists(data / rel)) {
      std::printf("[first picture] %s: %s missing, skipped\n", label, rel);
      continue;
    }
    expect_good_first_picture(data / rel, label);
  }
}

// The automatic isovalue on colin27: das-iso shows the whole head, its top included (10 %
// below the top of the head's bounding box a row is foreground across a third of its width),
// where 10 % of the maximum showed only the lower face.
TEST(CliFirstPicture, Colin27DasIsoShowsTheTopOfTheHead) {
  DASRAY_REQUIRE_SHARED_DATA(data);
  const fs::path input = data / "mri_head_colin27_ch2/ch2.nii.gz";
  if (!fs::exists(input)) GTEST_SKIP() << input << " missing";
  const fs::path out = dasray::test::temp_dir() / "ch2.png";
  std::string text;
  ASSERT_EQ(0, run_cli("render " + q(input) + " --mode das-iso --size 128x128 -o " + q(out), &text)) << text;
  const dasray::Image8 image = dasray::read_png(out);
  auto lit = [&](int x, int y) { return image.pixels[(std::size_t(y) * image.width + x) * image.channels + 1] >= 10; };
  int top = -1, bottom = -1, left = image.width, right = -1;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x)
      if (lit(x, y)) {
        if (top < 0) top = y;
        bottom = y, left = std::min(left, x), right = std::max(right, x);
      }
  ASSERT_GE(top, 0) << text;
  EXPECT_GE(bottom - top + 1, 0.7 * image.height);
  const int row = top + (bottom - top) / 10;
  int run = 0;
  for (int x = left; x <= right; ++x) run += lit(x, row);
  std::printf("[first picture] ch2 das-iso: head rows %d..%d, row %d lit over %d of %d columns\n", top, bottom, row, run,
              right - left + 1);
  EXPECT_GE(run, (right - left + 1) / 3);
}
