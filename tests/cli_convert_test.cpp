// dasray convert: every format it writes (NRRD, NIfTI .nii/.nii.gz, raw + JSON sidecar) read
// back with the same voxels and placement, directly and through every other format; a phantom
// and real scans (../shared/data, skipped with a message when absent) survive it; bad input
// gets one line, a non-zero exit and no file.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

#include "dasray/io.h"
#include "dasray/io_medical.h"
#include "dasray/phantom.h"
#include "test_support.h"

namespace dasray {
namespace {

namespace fs = std::filesystem;
using test::run_cli;

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

// Every name convert writes; MetaImage is read but not written.
const std::vector<std::string> kOutputs = {"nrrd", "nii", "nii.gz", "raw"};

Volume read_back(const fs::path& path) {
  const std::string name = path.filename().string();
  if (name.ends_with(".nii") || name.ends_with(".nii.gz")) return read_nifti(path);
  return read_volume(path);  // .raw finds its <path>.json sidecar
}

// A small volume of `type` with distinct values and the given placement.
Volume distinct_volume(ScalarType type, const Mat3& direction, Vec3 spacing, Vec3 origin) {
  Volume v({5, 4, 3}, type, spacing, origin);
  v.set_direction(direction);
  const bool is_signed = type == ScalarType::int16 || type == ScalarType::float32;
  for (std::int64_t k = 0; k < 3; ++k)
    for (std::int64_t j = 0; j < 4; ++j)
      for (std::int64_t i = 0; i < 5; ++i) {
        double value = static_cast<double>(i + 5 * j + 20 * k) * (type == ScalarType::uint8 ? 4 : 1000);
        if (is_signed) value -= 30000;
        if (type == ScalarType::float32) value = value / 7.0 + 0.125;
        v.set_value(i, j, k, type == ScalarType::float32 ? double(float(value)) : value);
      }
  v.update_range();
  return v;
}

// Axis permutation with a flip, and spacing and origin exact in float: NIfTI-1 (float32
// sform) keeps it bit for bit, so every format must.
Mat3 permuted() { return Mat3::from_columns({0, 1, 0}, {-1, 0, 0}, {0, 0, 1}); }
Vec3 kSpacing{0.5, 0.75, 2.5}, kOrigin{-12.5, 30.25, 7};

// Rotated 30 degrees about z and tilted: the writers' text and float32 round to the last bits.
Mat3 oblique() {
  const double c = std::cos(std::numbers::pi / 6), s = std::sin(std::numbers::pi / 6);
  const Vec3 x{c, s, 0};
  const Vec3 y = normalize(Vec3{-s * 0.8, c * 0.8, 0.6});
  return Mat3::from_columns(x, y, cross(x, y));
}

void expect_same_voxels(const Volume& a, const Volume& b, const std::string& what) {
  ASSERT_EQ(a.dims(), b.dims()) << what;
  ASSERT_EQ(a.type(), b.type()) << what;
  ASSERT_EQ(a.bytes().size(), b.bytes().size()) << what;
  EXPECT_EQ(std::memcmp(a.bytes().data(), b.bytes().data(), a.bytes().size()), 0) << what << ": voxels differ";
}

// tolerance 0: bit for bit (EXPECT_NEAR passes only |a - b| <= tolerance).
void expect_same_placement(const Volume& a, const Volume& b, double tolerance, const std::string& what) {
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(a.spacing_mm()[c], b.spacing_mm()[c], tolerance) << what << " spacing " << c;
    EXPECT_NEAR(a.origin_mm()[c], b.origin_mm()[c], tolerance) << what << " origin " << c;
    for (int r = 0; r < 3; ++r)
      EXPECT_NEAR(a.direction().m[r][c], b.direction().m[r][c], tolerance) << what << " direction " << r << c;
  }
}

// `dasray convert IN -o OUT`: exit 0 and the one line it prints.
void convert(const std::string& input, const fs::path& out, const std::string& expect_line) {
  std::string text;
  ASSERT_EQ(run_cli("convert " + input + " -o " + q(out), &text), 0) << text;
  EXPECT_EQ(text, "wrote " + out.string() + " (" + expect_line + ")\n");
}

class ConvertRoundTrip : public ::testing::TestWithParam<ScalarType> {};

TEST_P(ConvertRoundTrip, EveryFormatThenEveryOtherFormatKeepsVoxelsAndPlacement) {
  const fs::path dir = test::temp_dir();
  const Volume source = distinct_volume(GetParam(), permuted(), kSpacing, kOrigin);
  write_nrrd(dir / "source.nrrd", source);
  const std::string line = "5 x 4 x 3 " + std::string(scalar_name(GetParam()));
  for (const std::string& first : kOutputs) {
    const fs::path a = dir / ("a." + first);
    convert(q(dir / "source.nrrd"), a, line);
    const Volume back = read_back(a);
    expect_same_voxels(source, back, first);
    expect_same_placement(source, back, 0, first);
    for (const std::string& second : kOutputs) {
      const fs::path b = dir / ("a_" + first + "_then." + second);
      convert(q(a), b, line);
      const Volume again = read_back(b);
      expect_same_voxels(source, again, first + " then " + second);
      expect_same_placement(source, again, 0, first + " then " + second);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Types, ConvertRoundTrip,
                         ::testing::Values(ScalarType::uint8, ScalarType::uint16, ScalarType::int16, ScalarType::float32),
                         [](const auto& info) { return std::string(scalar_name(info.param)); });

TEST(Convert, ObliquePlacementSurvivesToTheLastBitsOfEachFormat) {
  const fs::path dir = test::temp_dir();
  const Volume source = distinct_volume(ScalarType::int16, oblique(), {0.7, 0.6, 1.3}, {-10.1, 20.2, 30.3});
  write_nrrd(dir / "source.nrrd", source);
  for (const std::string& ext : kOutputs) {
    const fs::path out = dir / ("out." + ext);
    convert(q(dir / "source.nrrd"), out, "5 x 4 x 3 int16");
    const Volume back = read_back(out);
    expect_same_voxels(source, back, ext);
    // NRRD and the sidecar write the shortest exact text; NIfTI-1 stores the affine as float32.
    expect_same_placement(source, back, ext.starts_with("nii") ? 2e-5 : 1e-12, ext);
  }
}

TEST(Convert, PhantomIsWrittenAsBuilt) {
  const fs::path dir = test::temp_dir();
  const Volume phantom = make_phantom("shepp-logan", 24);
  for (const std::string& ext : kOutputs) {
    const fs::path out = dir / ("phantom." + ext);
    convert("--phantom shepp-logan --phantom-size 24", out,
            "24 x 24 x 24 " + std::string(scalar_name(phantom.type())));
    const Volume back = read_back(out);
    expect_same_voxels(phantom, back, ext);
    expect_same_placement(phantom, back, 0, ext);
  }
}

TEST(Convert, ResampleWritesTheAskedGridOverTheSameBox) {
  const fs::path dir = test::temp_dir();
  const fs::path out = dir / "small.nrrd";
  convert("--phantom sphere --phantom-size 24 --resample 12,8,6", out, "12 x 8 x 6 " +
          std::string(scalar_name(make_phantom("sphere", 24).type())));
  const Volume phantom = make_phantom("sphere", 24), back = read_volume(out);
  ASSERT_EQ(back.dims(), (Dims{12, 8, 6}));
  // Same box [-0.5, n - 0.5] per axis (resample.h): n * spacing is kept.
  const double n[3] = {12, 8, 6};
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(n[c] * back.spacing_mm()[c], 24 * phantom.spacing_mm()[c], 1e-9) << c;
    // The box's corner (voxel -0.5) stays where it was.
    EXPECT_NEAR(back.origin_mm()[c] - 0.5 * back.spacing_mm()[c],
                phantom.origin_mm()[c] - 0.5 * phantom.spacing_mm()[c], 1e-9) << c;
  }
}

TEST(ConvertReal, HeadsqAndDicomForearmSurvive) {
  DASRAY_REQUIRE_SHARED_DATA(data);
  const fs::path dir = test::temp_dir();
  const fs::path headsq = data / "ct_head_vtk_headsq" / "slices" / "quarter.nhdr";
  const Volume ct = read_volume(headsq);
  for (const std::string& ext : kOutputs) {
    const fs::path out = dir / ("headsq." + ext);
    convert(q(headsq), out, "64 x 64 x 93 int16");
    const Volume back = read_back(out);
    expect_same_voxels(ct, back, "headsq " + ext);
    // Its 3.2 mm spacing is not a float: NIfTI-1 keeps it to float precision.
    expect_same_placement(ct, back, ext.starts_with("nii") ? 1e-6 : 0, "headsq " + ext);
  }
  const fs::path forearm = data / "dicom_mr_forearm_tcia_cptac_sar";
  const Volume mr = read_dicom(forearm);
  for (const std::string& ext : {std::string("nrrd"), std::string("nii.gz")}) {
    const fs::path out = dir / ("forearm." + ext);
    convert(q(forearm), out, "512 x 512 x 3 " + std::string(scalar_name(mr.type())));
    const Volume back = read_back(out);
    expect_same_voxels(mr, back, "forearm " + ext);
    expect_same_placement(mr, back, ext == "nrrd" ? 1e-12 : 1e-4, "forearm " + ext);
  }
}

// Runs `args`, expects `exit_code` and exactly one line containing `expect`.
void expect_refused(const std::string& args, int exit_code, const std::string& expect) {
  std::string text;
  EXPECT_EQ(run_cli(args, &text), exit_code) << args << "\n" << text;
  EXPECT_NE(text.find(expect), std::string::npos) << args << "\n" << text;
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1) << args << "\n" << text;
}

std::vector<std::string> names_in(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) names.push_back(entry.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

TEST(Convert, BadInputGetsOneLineANonZeroExitAndNoFile) {
  const fs::path dir = test::temp_dir();
  write_nrrd(dir / "in.nrrd", distinct_volume(ScalarType::uint8, Mat3::identity(), {1, 1, 1}, {0, 0, 0}));
  const std::string in = q(dir / "in.nrrd");

  // Names convert does not write (MetaImage is read only).
  for (const std::string name : {"out.png", "out.mha", "out", "out.nrrd.bak"})
    expect_refused("convert " + in + " -o " + q(dir / name), 2,
                   "output " + (dir / name).string() + ": expected a .nrrd, .nii, .nii.gz or .raw name");
  expect_refused("convert " + q(dir / "missing.nrrd") + " -o " + q(dir / "out.nrrd"), 1, "missing.nrrd");
  expect_refused("convert -o " + q(dir / "out.nrrd"), 2, "give either an input file or --phantom NAME");
  expect_refused("convert " + in, 2, "--output is required");

  // Unwritable: a folder that does not exist, or a folder where the file should go.
  fs::create_directories(dir / "taken.nrrd");
  fs::create_directories(dir / "taken.nii");
  fs::create_directories(dir / "taken.nii.gz");
  fs::create_directories(dir / "taken.raw");
  for (const std::string& ext : kOutputs) {
    expect_refused("convert " + in + " -o " + q(dir / "no" / "such" / ("out." + ext)), 1, "out." + ext);
    expect_refused("convert " + in + " -o " + q(dir / ("taken." + ext)), 1, "taken." + ext);
  }
  // The raw pair is written whole or not at all: a sidecar that cannot be written takes the
  // voxels with it.
  fs::create_directories(dir / "half.raw.json");
  expect_refused("convert " + in + " -o " + q(dir / "half.raw"), 1, "half.raw.json");
  EXPECT_EQ(names_in(dir), (std::vector<std::string>{"half.raw.json", "in.nrrd", "taken.nii", "taken.nii.gz",
                                                      "taken.nrrd", "taken.raw"}));
  EXPECT_FALSE(fs::exists(dir / "no"));
}

}  // namespace
}  // namespace dasray
