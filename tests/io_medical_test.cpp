// Medical readers: DICOM (GDCM), NIfTI (niftilib), InVesalius .inv3 (libarchive + tinyxml2).
// Synthetic files are written with the same libraries (GDCM ImageWriter, niftilib via
// write_nifti, libarchive) or byte by byte (a hand-made NIfTI-1 header), then read back; the real
// scans in ../shared/data are checked against their MANIFEST.md.
#include <archive.h>
#include <archive_entry.h>
// GDCM's headers include each other with quotes, so its folder needs no include path here.
#include <gdcm-3.0/gdcmAttribute.h>
#include <gdcm-3.0/gdcmImageChangeTransferSyntax.h>
#include <gdcm-3.0/gdcmImageWriter.h>
#include <gdcm-3.0/gdcmWriter.h>
#include <gtest/gtest.h>
#include <nifti/nifti1.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <numbers>
#include <numeric>
#include <optional>
#include <string>
#include <vector>

#include "dasray/io_medical.h"
#include "test_support.h"

namespace dasray {
namespace {

namespace fs = std::filesystem;

// Runs fn and returns the dasray::Error message it throws ("" when it does not throw).
template <class Fn>
std::string error_of(Fn&& fn) {
  try {
    fn();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

DicomReadOptions irregular() {
  DicomReadOptions options;
  options.allow_irregular_spacing = true;
  return options;
}

Vec3 world(const Volume& v, double i, double j, double k) {
  return v.origin_mm() + v.direction() * mul(Vec3{i, j, k}, v.spacing_mm());
}

void expect_near(Vec3 a, Vec3 b, double tolerance = 1e-4) {
  EXPECT_NEAR(a.x, b.x, tolerance);
  EXPECT_NEAR(a.y, b.y, tolerance);
  EXPECT_NEAR(a.z, b.z, tolerance);
}

std::string file_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

// ---------------------------------------------------------------- DICOM, written with GDCM

struct SliceSpec {
  std::int64_t columns = 4, rows = 3, frames = 1;
  gdcm::PixelFormat::ScalarType scalar = gdcm::PixelFormat::UINT16;
  unsigned bits_stored = 0;  // 0: all bits
  bool monochrome1 = false;
  Vec3 position{0, 0, 0};
  Vec3 row_dir{1, 0, 0}, col_dir{0, 1, 0};
  double spacing_x = 0.7, spacing_y = 0.6, spacing_z = 1;
  double slope = 1, intercept = 0;
  std::string series_uid = "1.2.826.0.1.3680043.2.1125.1";
  std::string sop_class = "1.2.840.10008.5.1.4.1.1.2";  // CT Image Storage
  std::string modality = "CT", description = "synthetic";
  int instance = 1;
  std::optional<WindowLevel> window;
  gdcm::TransferSyntax::TSType syntax = gdcm::TransferSyntax::ExplicitVRLittleEndian;
};

template <class T>
void write_slice(const fs::path& path, const SliceSpec& s, const std::vector<T>& pixels) {
  gdcm::ImageWriter writer;
  gdcm::Image& image = writer.GetImage();
  // GDCM keeps only NumberOfDimensions origin values: set it to 3 while giving the origin.
  image.SetNumberOfDimensions(3);
  const double origin[3] = {s.position.x, s.position.y, s.position.z};
  image.SetOrigin(origin);
  image.SetNumberOfDimensions(s.frames > 1 ? 3 : 2);
  image.SetDimension(0, static_cast<unsigned>(s.columns));
  image.SetDimension(1, static_cast<unsigned>(s.rows));
  if (s.frames > 1) image.SetDimension(2, static_cast<unsigned>(s.frames));
  gdcm::PixelFormat pf(s.scalar);
  if (s.bits_stored) pf.SetBitsStored(static_cast<unsigned short>(s.bits_stored));
  image.SetPixelFormat(pf);
  image.SetPhotometricInterpretation(s.monochrome1 ? gdcm::PhotometricInterpretation::MONOCHROME1
                                                   : gdcm::PhotometricInterpretation::MONOCHROME2);
  image.SetSpacing(0, s.spacing_x);
  image.SetSpacing(1, s.spacing_y);
  image.SetSpacing(2, s.spacing_z);
  const double cosines[6] = {s.row_dir.x, s.row_dir.y, s.row_dir.z, s.col_dir.x, s.col_dir.y, s.col_dir.z};
  image.SetDirectionCosines(cosines);
  image.SetSlope(s.slope);
  image.SetIntercept(s.intercept);
  image.SetTransferSyntax(gdcm::TransferSyntax::ExplicitVRLittleEndian);
  gdcm::DataElement pixel_data(gdcm::Tag(0x7fe0, 0x0010));
  pixel_data.SetByteValue(reinterpret_cast<const char*>(pixels.data()),
                          static_cast<uint32_t>(pixels.size() * sizeof(T)));
  image.SetDataElement(pixel_data);
  if (s.syntax != gdcm::TransferSyntax::ExplicitVRLittleEndian) {
    gdcm::ImageChangeTransferSyntax change;
    change.SetTransferSyntax(s.syntax);
    change.SetInput(image);
    ASSERT_TRUE(change.Change()) << "GDCM cannot encode " << gdcm::TransferSyntax::GetTSString(s.syntax);
    writer.SetImage(change.GetOutput());
  }

  gdcm::DataSet& ds = writer.GetFile().GetDataSet();
  const auto put = [&](const gdcm::Tag& tag, const std::string& value, gdcm::VR vr) {
    gdcm::DataElement de(tag);
    de.SetVR(vr);
    std::string padded = value;
    if (padded.size() % 2) padded += (vr == gdcm::VR::UI ? '\0' : ' ');
    de.SetByteValue(padded.data(), static_cast<uint32_t>(padded.size()));
    ds.Replace(de);
  };
  put(gdcm::Tag(0x0008, 0x0016), s.sop_class, gdcm::VR::UI);
  put(gdcm::Tag(0x0008, 0x0060), s.modality, gdcm::VR::CS);
  put(gdcm::Tag(0x0008, 0x103e), s.description, gdcm::VR::LO);
  put(gdcm::Tag(0x0020, 0x000e), s.series_uid, gdcm::VR::UI);
  put(gdcm::Tag(0x0020, 0x0013), std::to_string(s.instance), gdcm::VR::IS);
  if (s.window) {
    put(gdcm::Tag(0x0028, 0x1050), std::to_string(s.window->center), gdcm::VR::DS);
    put(gdcm::Tag(0x0028, 0x1051), std::to_string(s.window->width), gdcm::VR::DS);
  }
  writer.SetFileName(path.c_str());
  ASSERT_TRUE(writer.Write()) << path;
}

// Raw pixel of voxel (i, j) in slice k of the synthetic series: distinct everywhere.
std::uint16_t raw_value(std::int64_t i, std::int64_t j, std::int64_t k) {
  return static_cast<std::uint16_t>(1000 + 100 * k + 10 * j + i);
}

std::vector<std::uint16_t> slice_pixels(const SliceSpec& s, std::int64_t k) {
  std::vector<std::uint16_t> p;
  for (std::int64_t j = 0; j < s.rows; ++j)
    for (std::int64_t i = 0; i < s.columns; ++i) p.push_back(raw_value(i, j, k));
  return p;
}

// Writes slices at the given steps along the normal into `dir`, one file per slice.
void write_series(const fs::path& dir, SliceSpec s, const std::vector<double>& along_mm,
                  const std::vector<std::string>& names) {
  const Vec3 normal = cross(s.row_dir, s.col_dir);
  const Vec3 start = s.position;
  for (std::size_t k = 0; k < along_mm.size(); ++k) {
    s.position = start + normal * along_mm[k];
    s.instance = static_cast<int>(along_mm.size() - k);  // deliberately reversed
    write_slice(dir / names[k], s, slice_pixels(s, static_cast<std::int64_t>(k)));
  }
}

TEST(Dicom, SliceOrderComesFromPositionsNotNamesOrInstanceNumbers) {
  const fs::path dir = test::temp_dir();
  SliceSpec s;
  // Oblique: rows run along (cos 30, sin 30, 0), columns tilted towards feet.
  const double c = std::cos(std::numbers::pi / 6), sn = std::sin(std::numbers::pi / 6);
  s.row_dir = {c, sn, 0};
  s.col_dir = normalize(Vec3{-sn, c, 0.5});
  s.col_dir = normalize(s.col_dir - s.row_dir * dot(s.col_dir, s.row_dir));
  s.position = {-10, 20, 30};
  s.intercept = -1024;
  s.window = WindowLevel{40, 400};
  // File names sort as 3,0,4,1,2 of the true order; InstanceNumber runs backwards.
  write_series(dir, s, {0, 2.5, 5, 7.5, 10}, {"d.dcm", "b.dcm", "e.dcm", "a.dcm", "c.dcm"});

  MedicalInfo info;
  const Volume v = read_dicom(dir, {}, &info);
  ASSERT_EQ(v.dims(), (Dims{4, 3, 5}));
  EXPECT_EQ(v.type(), ScalarType::int16);  // raw uint16 - 1024 fits int16: Hounsfield units
  for (std::int64_t k = 0; k < 5; ++k)
    for (std::int64_t j = 0; j < 3; ++j)
      for (std::int64_t i = 0; i < 4; ++i) ASSERT_EQ(v.value_at(i, j, k), raw_value(i, j, k) - 1024.0) << i << j << k;
  expect_near(v.spacing_mm(), {0.7, 0.6, 2.5});
  expect_near(v.origin_mm(), s.position);
  expect_near(v.direction().column(0), s.row_dir);
  expect_near(v.direction().column(1), s.col_dir);
  expect_near(v.direction().column(2), cross(s.row_dir, s.col_dir));
  expect_near(world(v, 3, 2, 4), s.position + s.row_dir * 2.1 + s.col_dir * 1.2 + cross(s.row_dir, s.col_dir) * 10.0);
  EXPECT_EQ(v.value_min(), raw_value(0, 0, 0) - 1024.0);
  EXPECT_EQ(v.value_max(), raw_value(3, 2, 4) - 1024.0);
  EXPECT_EQ(info.modality, "CT");
  ASSERT_TRUE(info.default_window);
  EXPECT_DOUBLE_EQ(info.default_window->center, 40);
  EXPECT_DOUBLE_EQ(info.default_window->width, 400);
  EXPECT_TRUE(info.warnings.empty());
}

TEST(Dicom, ListsSeriesAndPicksTheLargestOrTheOneAsked) {
  const fs::path dir = test::temp_dir();
  SliceSpec big;
  big.series_uid = "1.2.3.4.1";
  big.description = "big";
  write_series(dir, big, {0, 1, 2, 3}, {"b1", "b2", "b3", "b4"});
  SliceSpec small = big;
  small.series_uid = "1.2.3.4.2";
  small.description = "small";
  small.modality = "MR";
  small.sop_class = "1.2.840.10008.5.1.4.1.1.4";  // MR Image Storage
  small.columns = 6;
  fs::create_directories(dir / "sub");
  write_series(dir / "sub", small, {0, 3}, {"s1", "s2"});
  std::ofstream(dir / "notes.txt") << "not DICOM\n";

  const auto series = list_dicom_series(dir);
  ASSERT_EQ(series.size(), 2u);
  EXPECT_EQ(series[0].uid, "1.2.3.4.1");
  EXPECT_EQ(series[0].description, "big");
  EXPECT_EQ(series[0].modality, "CT");
  EXPECT_EQ(series[0].slice_count, 4);
  EXPECT_EQ(series[0].dims, (Dims{4, 3, 4}));
  EXPECT_EQ(series[1].uid, "1.2.3.4.2");
  EXPECT_EQ(series[1].modality, "MR");
  EXPECT_EQ(series[1].dims, (Dims{6, 3, 2}));

  EXPECT_EQ(read_dicom(dir).dims(), (Dims{4, 3, 4}));
  MedicalInfo info;
  const Volume chosen = read_dicom(dir, {.series_uid = "1.2.3.4.2"}, &info);
  EXPECT_EQ(chosen.dims(), (Dims{6, 3, 2}));
  EXPECT_DOUBLE_EQ(chosen.spacing_mm().z, 3);
  EXPECT_EQ(info.description, "small");
  EXPECT_EQ(chosen.type(), ScalarType::uint16);  // no rescale: stored type kept
  const std::string message = error_of([&] { read_dicom(dir, {.series_uid = "9.9"}); });
  EXPECT_NE(message.find("no series 9.9 (found 1.2.3.4.1, 1.2.3.4.2)"), std::string::npos) << message;

  // An explicit file list reads just those files.
  EXPECT_EQ(read_dicom(std::vector<fs::path>{dir / "b1", dir / "b3"}).dims(), (Dims{4, 3, 2}));
}

TEST(Dicom, GapsDuplicatesAndUnevenStepsAreReported) {
  SliceSpec s;
  {
    const fs::path dir = test::temp_dir();
    write_series(dir, s, {0, 2, 4, 8}, {"1", "2", "3", "4"});
    const std::string message = error_of([&] { read_dicom(dir); });
    EXPECT_NE(
        message.find("1 missing slice(s): a gap of 4 mm between '3' (4 mm) and '4' (8 mm) where the series steps 2 mm"),
        std::string::npos)
        << message;
    MedicalInfo info;
    const Volume v = read_dicom(dir, irregular(), &info);
    EXPECT_NEAR(v.spacing_mm().z, 8.0 / 3.0, 1e-9);
    ASSERT_EQ(info.warnings.size(), 1u);
    EXPECT_NE(info.warnings[0].find("using the mean step"), std::string::npos);
  }
  {
    const fs::path dir = test::temp_dir();
    write_series(dir, s, {0, 2, 2, 4}, {"1", "2", "3", "4"});
    const std::string message = error_of([&] { read_dicom(dir, irregular()); });
    EXPECT_NE(message.find("duplicate slice position 2 mm along the normal: '2' and '3'"), std::string::npos)
        << message;
  }
  {
    const fs::path dir = test::temp_dir();
    write_series(dir, s, {0, 2, 4, 5.2, 7.2}, {"1", "2", "3", "4", "5"});
    const std::string message = error_of([&] { read_dicom(dir); });
    EXPECT_NE(message.find("non-uniform slice spacing: a step of 1.2 mm between '3'"), std::string::npos) << message;
  }
  {
    // Gantry tilt: positions drift along the rows as well as along the normal.
    const fs::path dir = test::temp_dir();
    for (int k = 0; k < 3; ++k) {
      SliceSpec t = s;
      t.position = {0.5 * k, 0, 2.0 * k};
      write_slice(dir / std::to_string(k), t, slice_pixels(t, k));
    }
    const std::string message = error_of([&] { read_dicom(dir); });
    EXPECT_NE(message.find("sideways from the slice normal (gantry tilt?)"), std::string::npos) << message;
  }
}

TEST(Dicom, Monochrome1IsInvertedAndEightBitPixelsAreRead) {
  const fs::path dir = test::temp_dir();
  SliceSpec s;
  s.scalar = gdcm::PixelFormat::UINT8;
  s.monochrome1 = true;
  s.sop_class = "1.2.840.10008.5.1.4.1.1.4";
  s.window = WindowLevel{50, 60};
  const std::vector<std::uint8_t> pixels = {0, 1, 2, 3, 10, 20, 30, 40, 200, 250, 254, 255};
  write_slice(dir / "mono1.dcm", s, pixels);
  MedicalInfo info;
  const Volume v = read_dicom(dir / "mono1.dcm", {}, &info);
  ASSERT_EQ(v.type(), ScalarType::uint8);
  for (int n = 0; n < 12; ++n) EXPECT_EQ(v.value_at(n % 4, n / 4, 0), 255 - pixels[static_cast<std::size_t>(n)]);
  ASSERT_TRUE(info.default_window);
  EXPECT_DOUBLE_EQ(info.default_window->center, 205);  // the window follows the inversion

  // Signed 8-bit (MONOCHROME2) widens to int16 and keeps its sign.
  SliceSpec t;
  t.scalar = gdcm::PixelFormat::INT8;
  const std::vector<std::int8_t> signed_pixels = {-128, -1, 0, 1, 2, 3, 4, 5, 6, 7, 100, 127};
  write_slice(dir / "int8.dcm", t, signed_pixels);
  const Volume w = read_dicom(dir / "int8.dcm");
  EXPECT_EQ(w.type(), ScalarType::int16);
  EXPECT_EQ(w.value_min(), -128);
  EXPECT_EQ(w.value_max(), 127);
  EXPECT_EQ(w.value_at(1, 0, 0), -1);
}

TEST(Dicom, SignedPixelsAndFractionalRescaleGiveFloat) {
  const fs::path dir = test::temp_dir();
  SliceSpec s;
  s.scalar = gdcm::PixelFormat::INT16;
  s.slope = 0.5;
  s.intercept = -10;
  std::vector<std::int16_t> pixels(12);
  std::iota(pixels.begin(), pixels.end(), -5);
  write_slice(dir / "x.dcm", s, pixels);
  const Volume v = read_dicom(dir);
  EXPECT_EQ(v.type(), ScalarType::float32);
  EXPECT_FLOAT_EQ(static_cast<float>(v.value_at(0, 0, 0)), -12.5f);
  EXPECT_FLOAT_EQ(static_cast<float>(v.value_at(3, 2, 0)), -7.0f);
}

class DicomCompressed : public ::testing::TestWithParam<gdcm::TransferSyntax::TSType> {};

TEST_P(DicomCompressed, DecodesLosslessSyntaxes) {
  const fs::path dir = test::temp_dir();
  SliceSpec s;
  s.scalar = gdcm::PixelFormat::INT16;
  s.columns = 16;
  s.rows = 8;
  s.syntax = GetParam();
  std::vector<std::int16_t> expected;
  for (int k = 0; k < 3; ++k) {
    std::vector<std::int16_t> pixels;
    for (int n = 0; n < 16 * 8; ++n) pixels.push_back(static_cast<std::int16_t>((n * 37 + k * 101) % 3000 - 1024));
    s.position = {0, 0, 1.5 * k};
    write_slice(dir / ("s" + std::to_string(2 - k)), s, pixels);
    expected.insert(expected.end(), pixels.begin(), pixels.end());
  }
  const Volume v = read_dicom(dir);
  ASSERT_EQ(v.dims(), (Dims{16, 8, 3}));
  ASSERT_EQ(v.type(), ScalarType::int16);
  EXPECT_EQ(0, std::memcmp(v.data<std::int16_t>(), expected.data(), expected.size() * 2));
}

INSTANTIATE_TEST_SUITE_P(Syntaxes, DicomCompressed,
                         ::testing::Values(gdcm::TransferSyntax::ImplicitVRLittleEndian,
                                           gdcm::TransferSyntax::RLELossless, gdcm::TransferSyntax::JPEGLSLossless,
                                           gdcm::TransferSyntax::JPEG2000Lossless,
                                           gdcm::TransferSyntax::JPEGLosslessProcess14_1));

TEST(Dicom, MultiFrameFileIsOneVolume) {
  const fs::path dir = test::temp_dir();
  SliceSpec s;
  s.frames = 3;
  s.spacing_z = 2;
  s.sop_class = "1.2.840.10008.5.1.4.1.1.2.1";  // Enhanced CT: positions per frame
  s.position = {5, 6, 7};
  std::vector<std::uint16_t> pixels;
  for (std::int64_t k = 0; k < 3; ++k) {
    const auto p = slice_pixels(s, k);
    pixels.insert(pixels.end(), p.begin(), p.end());
  }
  write_slice(dir / "multi.dcm", s, pixels);
  const Volume v = read_dicom(dir / "multi.dcm");
  ASSERT_EQ(v.dims(), (Dims{4, 3, 3}));
  EXPECT_EQ(v.value_at(2, 1, 2), raw_value(2, 1, 2));
  EXPECT_NEAR(v.spacing_mm().z, 2, 1e-6);
  expect_near(v.origin_mm(), {5, 6, 7});
}

TEST(Dicom, BadInputGetsOneLineErrors) {
  const fs::path dir = test::temp_dir();
  std::ofstream(dir / "readme.txt") << "hello\n";
  std::ofstream(dir / "noise.dcm") << std::string(600, 'x');
  std::string message = error_of([&] { read_dicom(dir); });
  EXPECT_EQ(message, dir.string() + ": no DICOM image found (2 file(s) looked at)");
  EXPECT_EQ(error_of([&] { list_dicom_series(dir / "missing"); }),
            (dir / "missing").string() + ": no such file or folder");

  // A truncated file inside a series: the whole read refuses, naming the file.
  const fs::path series = test::temp_dir();
  SliceSpec s;
  s.columns = 64;
  s.rows = 64;
  std::vector<std::uint16_t> pixels(64 * 64, 7);
  for (int k = 0; k < 3; ++k) {
    s.position = {0, 0, double(k)};
    write_slice(series / ("s" + std::to_string(k)), s, pixels);
  }
  fs::resize_file(series / "s1", fs::file_size(series / "s1") - 4000);
  message = error_of([&] { read_dicom(series); });
  EXPECT_EQ(message,
            (series / "s1").string() + ": Pixel Data is truncated: 4192 bytes left in the file, 8192 expected");
  EXPECT_EQ(message.find('\n'), std::string::npos);

  // Same series UID, different grid.
  const fs::path mixed = test::temp_dir();
  SliceSpec a, b;
  b.columns = 5;
  b.position = {0, 0, 1};
  write_slice(mixed / "a", a, slice_pixels(a, 0));
  write_slice(mixed / "b", b, slice_pixels(b, 1));
  message = error_of([&] { read_dicom(mixed); });
  EXPECT_NE(message.find("mixed series: '" + (mixed / "b").string() + "' has Columns x Rows 5x3"), std::string::npos)
      << message;
}

// A length field larger than the file (what fuzz_dicom found GDCM allocating gigabytes for) is
// refused by the length screen, naming the element, before GDCM sees the file.
TEST(Dicom, ElementLengthPastTheEndOfTheFileIsRefused) {
  const fs::path dir = test::temp_dir();
  SliceSpec s;
  s.description = "forged";
  write_slice(dir / "slice.dcm", s, slice_pixels(s, 0));
  std::string bytes = file_bytes(dir / "slice.dcm");
  // SeriesDescription (0008,103e), explicit VR LO: tag, "LO", a 2-byte length.
  const std::size_t at = bytes.find(std::string("\x08\x00\x3e\x10LO", 6));
  ASSERT_NE(at, std::string::npos);
  bytes[at + 6] = '\xf0';
  bytes[at + 7] = '\xff';
  std::ofstream(dir / "slice.dcm", std::ios::binary) << bytes;
  const std::size_t left = bytes.size() - at - 8;
  const std::string expected = (dir / "slice.dcm").string() + ": element (0008,103e) declares 65520 bytes, only " +
                               std::to_string(left) + " left in the file (corrupt or truncated)";
  EXPECT_EQ(error_of([&] { read_dicom(dir); }), expected);
  EXPECT_EQ(error_of([&] { list_dicom_series(dir); }), expected);
}

TEST(Dicom, LooksLikeDicom) {
  const fs::path dir = test::temp_dir();
  SliceSpec s;
  write_slice(dir / "x", s, slice_pixels(s, 0));
  EXPECT_TRUE(looks_like_dicom(dir));
  EXPECT_TRUE(looks_like_dicom(dir / "x"));
  std::ofstream(dir / "y") << "text";
  EXPECT_FALSE(looks_like_dicom(dir / "y"));
}

// Series grouping (dicom_scan.cpp): equal slice counts order by UID, a file without a
// SeriesInstanceUID forms its own series, padding is trimmed and multi-frame files count frames.
TEST(Dicom, SeriesListingTiesPaddingMissingUidsAndFrameCounts) {
  const fs::path dir = test::temp_dir();
  SliceSpec nine;
  nine.series_uid = "1.2.9";
  nine.description = "odd";  // padded to "odd " in the file
  write_series(dir, nine, {0, 1}, {"n1", "n2"});
  SliceSpec ten = nine;
  ten.series_uid = "1.2.10";
  write_series(dir, ten, {0, 1}, {"t1", "t2"});
  SliceSpec multi = nine;
  multi.series_uid = "1.2.11.5";  // odd length: padded with NUL
  multi.frames = 3;
  multi.sop_class = "1.2.840.10008.5.1.4.1.1.2.1";
  std::vector<std::uint16_t> pixels;
  for (std::int64_t k = 0; k < 3; ++k) {
    const auto p = slice_pixels(multi, k);
    pixels.insert(pixels.end(), p.begin(), p.end());
  }
  write_slice(dir / "m", multi, pixels);
  SliceSpec no_uid = nine;
  no_uid.series_uid = "";
  write_slice(dir / "u", no_uid, slice_pixels(no_uid, 0));

  const auto series = list_dicom_series(dir);
  ASSERT_EQ(series.size(), 4u);
  EXPECT_EQ(series[0].uid, "1.2.11.5");  // 3 frames in one file
  EXPECT_EQ(series[0].slice_count, 3);
  EXPECT_EQ(series[0].dims, (Dims{4, 3, 3}));
  EXPECT_EQ(series[1].uid, "1.2.10");  // 2 slices each: "1.2.10" < "1.2.9" as text
  EXPECT_EQ(series[2].uid, "1.2.9");
  EXPECT_EQ(series[2].description, "odd");
  EXPECT_EQ(series[3].uid, "");
  EXPECT_EQ(series[3].slice_count, 1);
  // The default read takes the most slices; a tie would take the first listed.
  EXPECT_EQ(read_dicom(dir).dims(), (Dims{4, 3, 3}));
  MedicalInfo info;
  EXPECT_EQ(read_dicom(dir, {.series_uid = "1.2.9"}, &info).dims(), (Dims{4, 3, 2}));
  EXPECT_EQ(info.series_uid, "1.2.9");
}

// A DICOM file without Rows and Columns (a structured report) is no image: skipped in a
// folder, and alone it is "no DICOM image found".
TEST(Dicom, FilesWithoutPixelsAreNotImages) {
  const fs::path dir = test::temp_dir();
  gdcm::Writer writer;
  gdcm::DataSet& ds = writer.GetFile().GetDataSet();
  const auto put = [&](const gdcm::Tag& tag, std::string value, gdcm::VR vr) {
    gdcm::DataElement de(tag);
    de.SetVR(vr);
    if (value.size() % 2) value += (vr == gdcm::VR::UI ? '\0' : ' ');
    de.SetByteValue(value.data(), static_cast<uint32_t>(value.size()));
    ds.Replace(de);
  };
  put(gdcm::Tag(0x0008, 0x0016), "1.2.840.10008.5.1.4.1.1.88.11", gdcm::VR::UI);  // Basic Text SR
  put(gdcm::Tag(0x0008, 0x0018), "1.2.3.4.5.6", gdcm::VR::UI);
  put(gdcm::Tag(0x0008, 0x0060), "SR", gdcm::VR::CS);
  put(gdcm::Tag(0x0020, 0x000e), "1.2.3.4.7", gdcm::VR::UI);
  writer.GetFile().GetHeader().SetDataSetTransferSyntax(gdcm::TransferSyntax::ExplicitVRLittleEndian);
  writer.SetFileName((dir / "report.dcm").c_str());
  ASSERT_TRUE(writer.Write());
  ASSERT_TRUE(looks_like_dicom(dir / "report.dcm"));
  EXPECT_EQ(error_of([&] { list_dicom_series(dir / "report.dcm"); }),
            (dir / "report.dcm").string() + ": no DICOM image found (1 file(s) looked at)");

  SliceSpec s;
  write_slice(dir / "image.dcm", s, slice_pixels(s, 0));
  const auto series = list_dicom_series(dir);
  ASSERT_EQ(series.size(), 1u);
  EXPECT_EQ(series[0].slice_count, 1);
  EXPECT_EQ(read_dicom(dir).dims(), (Dims{4, 3, 1}));
}

// GDCM asserts SamplesPerPixel <= 4 when decoding; the scan refuses more, naming the file.
TEST(Dicom, SamplesPerPixelAboveFourIsRefusedByTheScan) {
  const fs::path dir = test::temp_dir();
  SliceSpec s;
  write_slice(dir / "s.dcm", s, slice_pixels(s, 0));
  std::string bytes = file_bytes(dir / "s.dcm");
  const std::string samples("\x28\x00\x02\x00US\x02\x00\x01\x00", 10);  // (0028,0002) US 1
  const std::size_t at = bytes.find(samples);
  ASSERT_NE(at, std::string::npos);
  bytes[at + 8] = 5;
  std::ofstream(dir / "s.dcm", std::ios::binary) << bytes;
  const std::string expected =
      (dir / "s.dcm").string() + ": SamplesPerPixel (0028,0002) is 5, expected 1 (grey) or 3 (colour)";
  EXPECT_EQ(error_of([&] { list_dicom_series(dir); }), expected);
  EXPECT_EQ(error_of([&] { read_dicom(dir); }), expected);
}

// A file without the DICM preamble whose lengths run past its end is not DICOM for us: left
// out of the folder rather than refusing it (one with the preamble refuses the read).
TEST(Dicom, ALengthBrokenFileWithoutPreambleIsLeftOut) {
  const fs::path dir = test::temp_dir();
  SliceSpec s;
  write_slice(dir / "good.dcm", s, slice_pixels(s, 0));
  // Implicit-VR-looking bytes: tag (0010,0010), length 0x7fffffff, then almost nothing.
  std::ofstream(dir / "junk", std::ios::binary) << std::string("\x10\x00\x10\x00\xff\xff\xff\x7f" "abcd", 12);
  EXPECT_EQ(list_dicom_series(dir).size(), 1u);
  EXPECT_EQ(read_dicom(dir).dims(), (Dims{4, 3, 1}));
}

TEST(Dicom, LooksLikeDicomOnlyAtTheTopLevelAndNeedsTheWholePreamble) {
  const fs::path dir = test::temp_dir();
  EXPECT_FALSE(looks_like_dicom(dir));                // empty folder
  EXPECT_FALSE(looks_like_dicom(dir / "missing"));    // nothing there
  fs::create_directories(dir / "sub");
  SliceSpec s;
  write_slice(dir / "sub" / "x", s, slice_pixels(s, 0));
  EXPECT_FALSE(looks_like_dicom(dir));  // only a subfolder holds DICOM
  EXPECT_TRUE(looks_like_dicom(dir / "sub"));
  std::ofstream(dir / "short", std::ios::binary) << std::string(128, '\0') + "DIC";
  EXPECT_FALSE(looks_like_dicom(dir / "short"));
  // The reader itself searches folders recursively.
  EXPECT_EQ(list_dicom_series(dir).size(), 1u);
}

// ---------------------------------------------------------------- DICOM, real series

TEST(DicomReal, MrBrainSeries) {
  DASRAY_REQUIRE_SHARED_DATA(data);
  MedicalInfo info;
  const Volume v = read_dicom(data / "dicom_mr_brain_tcia_vsseg" / "series", {}, &info);
  EXPECT_EQ(v.dims(), (Dims{512, 512, 24}));
  EXPECT_EQ(v.type(), ScalarType::uint16);
  expect_near(v.spacing_mm(), {0.41015625, 0.41015625, 1.5}, 1e-3);
  EXPECT_EQ(v.value_min(), 0);
  EXPECT_EQ(v.value_max(), 1826);
  EXPECT_NEAR(v.origin_mm().z, -20.0007, 1e-3);  // 1-049.dcm, the inferior end
  EXPECT_NEAR(world(v, 0, 0, 23).z, 14.4993, 1e-2);
  EXPECT_NEAR(v.direction().column(0).x, 1, 1e-3);  // rows run to patient left
  EXPECT_NEAR(v.direction().column(1).y, 1, 1e-3);  // columns run to posterior
  EXPECT_NEAR(v.direction().column(2).z, 1, 1e-3);  // slices run to superior
  EXPECT_EQ(info.modality, "MR");
  EXPECT_EQ(info.description, "t1_mpr_tra_gk_v4");
  ASSERT_TRUE(info.default_window);
  EXPECT_DOUBLE_EQ(info.default_window->center, 606);
  EXPECT_DOUBLE_EQ(info.default_window->width, 1168);
  const auto series = list_dicom_series(data / "dicom_mr_brain_tcia_vsseg");
  ASSERT_EQ(series.size(), 1u);
  EXPECT_EQ(series[0].slice_count, 24);
}

TEST(DicomReal, MrForearmSeriesOrderedByPosition) {
  DASRAY_REQUIRE_SHARED_DATA(data);
  const fs::path dir = data / "dicom_mr_forearm_tcia_cptac_sar";
  MedicalInfo info;
  const Volume v = read_dicom(dir, {}, &info);
  EXPECT_EQ(v.dims(), (Dims{512, 512, 3}));
  expect_near(v.spacing_mm(), {0.9765625, 0.9765625, 12}, 1e-3);
  EXPECT_EQ(v.value_min(), 0);
  EXPECT_EQ(v.value_max(), 346);
  EXPECT_NEAR(v.origin_mm().z, -12, 1e-3);  // file 1-3 comes first
  EXPECT_EQ(info.series_uid, "1.3.6.1.4.1.14519.5.2.1.6450.2626.543752157596610030891930347431");
  ASSERT_TRUE(info.default_window);
  EXPECT_DOUBLE_EQ(info.default_window->center, 171);
  EXPECT_DOUBLE_EQ(info.default_window->width, 400);
  // Slice k = 0 holds the pixels of 1-3.dcm, the top-named file's slice is k = 2.
  const Volume last = read_dicom(dir / "1-1.dcm");
  const Volume first = read_dicom(dir / "1-3.dcm");
  const std::size_t plane = 512 * 512 * 2;
  EXPECT_EQ(0, std::memcmp(v.bytes().data(), first.bytes().data(), plane));
  EXPECT_EQ(0, std::memcmp(v.bytes().data() + 2 * plane, last.bytes().data(), plane));
}

// ---------------------------------------------------------------- NIfTI

// A 5 x 4 x 3 int16 volume, value i + 10 j + 100 k, with an oblique LPS placement.
Volume asymmetric_volume() {
  Volume v({5, 4, 3}, ScalarType::int16, {0.5, 1.25, 2}, {10, -20, 30});
  for (std::int64_t k = 0; k < 3; ++k)
    for (std::int64_t j = 0; j < 4; ++j)
      for (std::int64_t i = 0; i < 5; ++i) v.set_value(i, j, k, static_cast<double>(i + 10 * j + 100 * k - 50));
  const double c = std::cos(0.3), s = std::sin(0.3);
  // Left-handed on purpose (k axis flipped): the reader must keep the handedness.
  v.set_direction(Mat3::from_columns({c, s, 0}, {-s, c, 0}, {0, 0, -1}));
  v.update_range();
  return v;
}

class NiftiRoundTrip : public ::testing::TestWithParam<std::pair<std::string, int>> {};

TEST_P(NiftiRoundTrip, PlacementAndValuesSurvive) {
  const auto [name, version] = GetParam();
  const fs::path path = test::temp_dir() / name;
  const Volume v = asymmetric_volume();
  write_nifti(path, v, version);
  const Volume r = read_nifti(path);
  ASSERT_EQ(r.dims(), v.dims());
  ASSERT_EQ(r.type(), ScalarType::int16);
  EXPECT_EQ(0, std::memcmp(r.bytes().data(), v.bytes().data(), v.bytes().size()));
  expect_near(r.spacing_mm(), v.spacing_mm());
  // Voxels (0,0,0), (n-1,0,0) and (0,0,n-1) land where the written volume put them (LPS).
  expect_near(world(r, 0, 0, 0), {10, -20, 30});
  expect_near(world(r, 4, 0, 0), {10 + 2 * std::cos(0.3), -20 + 2 * std::sin(0.3), 30});
  expect_near(world(r, 0, 0, 2), {10, -20, 26});
  expect_near(world(r, 4, 3, 2), world(v, 4, 3, 2));
  EXPECT_EQ(r.value_min(), -50);
  EXPECT_EQ(r.value_max(), 4 + 30 + 200 - 50);
}

INSTANTIATE_TEST_SUITE_P(Files, NiftiRoundTrip,
                         ::testing::Values(std::pair<std::string, int>{"a.nii", 1},
                                           std::pair<std::string, int>{"a.nii.gz", 1},
                                           std::pair<std::string, int>{"a.hdr", 1},
                                           std::pair<std::string, int>{"b.nii", 2},
                                           std::pair<std::string, int>{"b.nii.gz", 2}));

// A NIfTI-1 .nii written byte by byte, independent of niftilib's writer.
struct HandNifti {
  nifti_1_header h{};
  std::vector<char> data;

  HandNifti(short datatype, short bitpix, std::array<short, 3> dims) {
    h.sizeof_hdr = 348;
    h.dim[0] = 3;
    for (int i = 0; i < 3; ++i) h.dim[i + 1] = dims[static_cast<std::size_t>(i)];
    for (int i = 4; i < 8; ++i) h.dim[i] = 1;
    h.datatype = datatype;
    h.bitpix = bitpix;
    for (int i = 0; i < 8; ++i) h.pixdim[i] = 1;
    h.vox_offset = 352;
    std::memcpy(h.magic, "n+1", 4);
  }
  void write(const fs::path& path) const {
    std::ofstream out(path, std::ios::binary);
    out.write(reinterpret_cast<const char*>(&h), sizeof h);
    out.write("\0\0\0\0", 4);
    out.write(data.data(), static_cast<std::streamsize>(data.size()));
  }
  template <class T>
  void set(const std::vector<T>& values) {
    const char* bytes = reinterpret_cast<const char*>(values.data());
    data.assign(bytes, bytes + values.size() * sizeof(T));
  }
};

TEST(Nifti, SformRasBecomesLpsAndWinsOverQform) {
  const fs::path path = test::temp_dir() / "hand.nii";
  HandNifti n(DT_UINT8, 8, {4, 2, 2});
  n.set(std::vector<std::uint8_t>(16, 3));
  // sform: i runs to RAS -x (patient right to left = LPS +x), j to RAS +y, k to RAS +z.
  n.h.sform_code = NIFTI_XFORM_SCANNER_ANAT;
  const float srow[3][4] = {{-2, 0, 0, 10}, {0, 3, 0, -20}, {0, 0, 4, 5}};
  std::memcpy(n.h.srow_x, srow[0], sizeof srow[0]);
  std::memcpy(n.h.srow_y, srow[1], sizeof srow[1]);
  std::memcpy(n.h.srow_z, srow[2], sizeof srow[2]);
  n.h.qform_code = NIFTI_XFORM_SCANNER_ANAT;  // identity quaternion, must be ignored
  n.write(path);
  const Volume v = read_nifti(path);
  expect_near(v.spacing_mm(), {2, 3, 4});
  expect_near(world(v, 0, 0, 0), {-10, 20, 5});      // RAS (10, -20, 5)
  expect_near(world(v, 3, 0, 0), {-10 + 6, 20, 5});  // RAS (4, -20, 5): 6 mm to patient left
  expect_near(world(v, 0, 1, 1), {-10, 20 - 3, 9});  // RAS +y (anterior) = LPS -y
}

TEST(Nifti, QformWhenNoSform) {
  const fs::path path = test::temp_dir() / "q.nii";
  HandNifti n(DT_INT16, 16, {3, 2, 2});
  n.set(std::vector<std::int16_t>(12, -7));
  n.h.qform_code = NIFTI_XFORM_SCANNER_ANAT;
  n.h.quatern_d = 1;  // 180 degrees about z: RAS (-x, -y, z) axes, i.e. LPS identity
  n.h.pixdim[0] = 1;
  n.h.qoffset_x = 10;
  n.h.qoffset_y = 20;
  n.h.qoffset_z = 30;
  n.write(path);
  const Volume v = read_nifti(path);
  EXPECT_EQ(v.type(), ScalarType::int16);
  EXPECT_EQ(v.value_min(), -7);
  expect_near(world(v, 0, 0, 0), {-10, -20, 30});
  expect_near(world(v, 2, 1, 1), {-8, -19, 31});
}

TEST(Nifti, DatatypesAndScaling) {
  const fs::path dir = test::temp_dir();
  {
    HandNifti n(DT_INT32, 32, {2, 2, 1});
    n.set(std::vector<std::int32_t>{-3, 0, 1000, 32767});
    n.write(dir / "i32.nii");
    const Volume v = read_nifti(dir / "i32.nii");
    EXPECT_EQ(v.type(), ScalarType::int16);  // every value fits
    EXPECT_EQ(v.value_max(), 32767);
  }
  {
    HandNifti n(DT_INT32, 32, {2, 2, 1});
    n.set(std::vector<std::int32_t>{0, 1, 2, 60000});
    n.write(dir / "i32u.nii");
    EXPECT_EQ(read_nifti(dir / "i32u.nii").type(), ScalarType::uint16);
  }
  {
    HandNifti n(DT_FLOAT64, 64, {2, 2, 1});
    n.set(std::vector<double>{0.5, 1, 2, 3});
    n.write(dir / "f64.nii");
    const Volume v = read_nifti(dir / "f64.nii");
    EXPECT_EQ(v.type(), ScalarType::float32);
    EXPECT_FLOAT_EQ(static_cast<float>(v.value_min()), 0.5f);
  }
  {
    HandNifti n(DT_UINT16, 16, {2, 2, 1});
    n.set(std::vector<std::uint16_t>{0, 1, 2, 65535});
    n.write(dir / "u16.nii");
    EXPECT_EQ(read_nifti(dir / "u16.nii").type(), ScalarType::uint16);
  }
  {
    HandNifti n(DT_UINT8, 8, {2, 2, 1});
    n.set(std::vector<std::uint8_t>{0, 1, 2, 200});
    n.h.scl_slope = 2;
    n.h.scl_inter = -100;
    n.write(dir / "scaled.nii");
    const Volume v = read_nifti(dir / "scaled.nii");
    EXPECT_EQ(v.type(), ScalarType::int16);
    EXPECT_EQ(v.value_min(), -100);
    EXPECT_EQ(v.value_max(), 300);
  }
  {
    HandNifti n(DT_FLOAT32, 32, {2, 2, 1});
    n.set(std::vector<float>{1, NAN, 2, 3});
    n.write(dir / "nan.nii");
    const Volume v = read_nifti(dir / "nan.nii");  // niftilib itself sets bad floats to 0
    EXPECT_EQ(v.value_at(1, 0, 0), 0);
    EXPECT_EQ(v.value_max(), 3);
  }
}

TEST(Nifti, BadInputGetsOneLineErrors) {
  const fs::path dir = test::temp_dir();
  // Dims promise 10 x 10 x 10 int16 voxels; the file holds 100 bytes of them.
  HandNifti n(DT_INT16, 16, {10, 10, 10});
  n.data.assign(100, 0);
  n.write(dir / "short.nii");
  EXPECT_EQ(error_of([&] { read_nifti(dir / "short.nii"); }),
            (dir / "short.nii").string() +
                ": dims 10 x 10 x 10 (1000 voxels of INT16) need 2000 bytes from offset 352, 'short.nii' has 452");

  // A .nii.gz cut in half.
  Volume big({64, 64, 64}, ScalarType::int16);
  for (std::size_t i = 0; i < big.bytes().size(); ++i) big.bytes()[i] = static_cast<std::byte>((i * 7919) % 251);
  write_nifti(dir / "whole.nii.gz", big);
  fs::copy_file(dir / "whole.nii.gz", dir / "cut.nii.gz");
  fs::resize_file(dir / "cut.nii.gz", fs::file_size(dir / "whole.nii.gz") / 2);
  std::string message = error_of([&] { read_nifti(dir / "cut.nii.gz"); });
  EXPECT_EQ(
      message,
      (dir / "cut.nii.gz").string() +
          ": voxel data is truncated or unreadable (524288 bytes expected; gzip stream ended early or is corrupt)");
  // Cut inside the header.
  fs::copy_file(dir / "whole.nii.gz", dir / "stub.nii.gz");
  fs::resize_file(dir / "stub.nii.gz", 30);
  message = error_of([&] { read_nifti(dir / "stub.nii.gz"); });
  EXPECT_NE(message.find("not a readable NIfTI-1/2 header"), std::string::npos) << message;

  std::ofstream(dir / "text.nii") << std::string(400, 'z');
  message = error_of([&] { read_nifti(dir / "text.nii"); });
  EXPECT_NE(message.find("text.nii: not a readable NIfTI-1/2 header"), std::string::npos) << message;
  EXPECT_EQ(error_of([&] { read_nifti(dir / "none.nii"); }), (dir / "none.nii").string() + ": no such file");

  HandNifti complex(DT_COMPLEX64, 64, {1, 1, 1});
  complex.data.assign(8, 0);
  complex.write(dir / "complex.nii");
  message = error_of([&] { read_nifti(dir / "complex.nii"); });
  EXPECT_NE(message.find("datatype 32 (COMPLEX64)"), std::string::npos) << message;
}

TEST(NiftiReal, Colin27Ch2) {
  DASRAY_REQUIRE_SHARED_DATA(data);
  const Volume v = read_nifti(data / "mri_head_colin27_ch2" / "ch2.nii.gz");
  EXPECT_EQ(v.dims(), (Dims{181, 217, 181}));
  EXPECT_EQ(v.type(), ScalarType::uint8);
  expect_near(v.spacing_mm(), {1, 1, 1});
  EXPECT_EQ(v.value_min(), 0);
  EXPECT_EQ(v.value_max(), 254);
  // sform (MNI): RAS = (i - 90, j - 125, k - 71); LPS negates x and y.
  expect_near(world(v, 0, 0, 0), {90, 125, -71});
  expect_near(world(v, 180, 0, 0), world(v, 0, 0, 0) + Vec3{-180, 0, 0});  // i runs to patient right
  expect_near(world(v, 0, 216, 0), world(v, 0, 0, 0) + Vec3{0, -216, 0});  // j runs anterior
  expect_near(world(v, 0, 0, 180), world(v, 0, 0, 0) + Vec3{0, 0, 180});   // k runs superior
}

// ---------------------------------------------------------------- InVesalius .inv3

std::string plist(const std::string& dtype, const std::string& shape, const std::string& spacing) {
  return R"(<?xml version="1.0" encoding="UTF-8"?>
<!DOCTYPE plist PUBLIC "-//Apple Computer//DTD PLIST 1.0//EN" "http://www.apple.com/DTDs/PropertyList-1.0.dtd">
<plist version="1.0"><dict>
  <key>matrix</key><dict><key>dtype</key><string>)" +
         dtype + R"(</string>
    <key>filename</key><string>matrix.dat</string><key>shape</key><array>)" +
         shape + R"(</array></dict>
  <key>modality</key><string>CT</string><key>name</key><string>tiny</string>
  <key>spacing</key><array>)" +
         spacing + R"(</array>
  <key>window_level</key><real>40.0</real><key>window_width</key><real>350.0</real>
</dict></plist>)";
}

void write_tar_gz(const fs::path& path, const std::vector<std::pair<std::string, std::string>>& entries) {
  archive* a = archive_write_new();
  archive_write_add_filter_gzip(a);
  archive_write_set_format_pax_restricted(a);
  ASSERT_EQ(archive_write_open_filename(a, path.c_str()), ARCHIVE_OK);
  for (const auto& [name, body] : entries) {
    archive_entry* e = archive_entry_new();
    archive_entry_set_pathname(e, name.c_str());
    archive_entry_set_size(e, static_cast<la_int64_t>(body.size()));
    archive_entry_set_filetype(e, AE_IFREG);
    archive_entry_set_perm(e, 0644);
    archive_write_header(a, e);
    archive_write_data(a, body.data(), body.size());
    archive_entry_free(e);
  }
  archive_write_close(a);
  archive_write_free(a);
}

TEST(Inv3, SyntheticProjectEitherEntryOrder) {
  const fs::path dir = test::temp_dir();
  std::vector<std::int16_t> values(4 * 3 * 2);
  std::iota(values.begin(), values.end(), -1000);
  const std::string raw(reinterpret_cast<const char*>(values.data()), values.size() * 2);
  const std::string meta = plist("int16", "<integer>2</integer><integer>3</integer><integer>4</integer>",
                                 "<real>0.5</real><real>0.75</real><integer>2</integer>");
  write_tar_gz(dir / "a.inv3", {{"tmpx/main.plist", meta}, {"tmpx/matrix.dat", raw}});
  write_tar_gz(dir / "b.inv3",
               {{"tmpx/matrix.dat", raw}, {"tmpx/mask_0.plist", "<plist/>"}, {"tmpx/main.plist", meta}});
  for (const char* name : {"a.inv3", "b.inv3"}) {
    MedicalInfo info;
    const Volume v = read_inv3(dir / name, &info);
    ASSERT_EQ(v.dims(), (Dims{4, 3, 2})) << name;
    EXPECT_EQ(v.type(), ScalarType::int16);
    expect_near(v.spacing_mm(), {0.5, 0.75, 2});
    EXPECT_EQ(v.value_at(1, 0, 0), -999);
    EXPECT_EQ(v.value_at(3, 2, 1), -977);
    EXPECT_EQ(info.modality, "CT");
    EXPECT_EQ(info.description, "tiny");
    ASSERT_TRUE(info.default_window);
    EXPECT_DOUBLE_EQ(info.default_window->center, 40);
    EXPECT_DOUBLE_EQ(info.default_window->width, 350);
  }
}

TEST(Inv3, BadInputGetsOneLineErrors) {
  const fs::path dir = test::temp_dir();
  const std::string meta = plist("int16", "<integer>2</integer><integer>3</integer><integer>4</integer>",
                                 "<real>1</real><real>1</real><real>1</real>");
  write_tar_gz(dir / "short.inv3", {{"t/main.plist", meta}, {"t/matrix.dat", std::string(10, '\0')}});
  EXPECT_EQ(error_of([&] { read_inv3(dir / "short.inv3"); }),
            (dir / "short.inv3").string() + ": 'matrix.dat' has 10 bytes, shape 2 x 3 x 4 of int16 needs 48");
  write_tar_gz(dir / "noplist.inv3", {{"t/matrix.dat", std::string(48, '\0')}});
  EXPECT_EQ(error_of([&] { read_inv3(dir / "noplist.inv3"); }),
            (dir / "noplist.inv3").string() + ": no main.plist in the archive (not an InVesalius project?)");
  write_tar_gz(dir / "badxml.inv3", {{"t/main.plist", "<plist><dict>"}});
  std::string message = error_of([&] { read_inv3(dir / "badxml.inv3"); });
  EXPECT_NE(message.find("main.plist: not valid XML"), std::string::npos) << message;
  const std::string complex_meta = plist("complex64", "<integer>1</integer><integer>1</integer><integer>1</integer>",
                                         "<real>1</real><real>1</real><real>1</real>");
  write_tar_gz(dir / "complex.inv3", {{"t/main.plist", complex_meta}, {"t/matrix.dat", std::string(8, '\0')}});
  message = error_of([&] { read_inv3(dir / "complex.inv3"); });
  EXPECT_NE(message.find("'matrix.dtype' complex64"), std::string::npos) << message;
  std::ofstream(dir / "text.inv3") << "hello";
  message = error_of([&] { read_inv3(dir / "text.inv3"); });
  EXPECT_NE(message.find("text.inv3: "), std::string::npos) << message;

  // A big project cut short: libarchive reports the truncated gzip stream.
  std::string noise(200000, '\0');
  for (std::size_t i = 0; i < noise.size(); ++i) noise[i] = static_cast<char>((i * 2654435761u) >> 13);
  const std::string big_meta = plist("int16", "<integer>1</integer><integer>100</integer><integer>1000</integer>",
                                     "<real>1</real><real>1</real><real>1</real>");
  write_tar_gz(dir / "big.inv3", {{"t/main.plist", big_meta}, {"t/matrix.dat", noise}});
  fs::resize_file(dir / "big.inv3", fs::file_size(dir / "big.inv3") / 2);
  message = error_of([&] { read_inv3(dir / "big.inv3"); });
  EXPECT_NE(message.find("big.inv3: "), std::string::npos) << message;
  EXPECT_NE(message.find("truncated gzip input"), std::string::npos) << message;
}

TEST(Inv3Real, CraniumFromInvesaliusExamples) {
  const fs::path path = "/usr/share/doc/invesalius-examples/examples/Cranium.inv3";
  if (!fs::exists(path)) GTEST_SKIP() << path << " not found: apt-get install invesalius-examples to run this test";
  MedicalInfo info;
  const Volume v = read_inv3(path, &info);
  EXPECT_EQ(v.dims(), (Dims{256, 256, 108}));
  EXPECT_EQ(v.type(), ScalarType::int16);
  expect_near(v.spacing_mm(), {0.9570312, 0.9570312, 1.5}, 1e-6);
  EXPECT_EQ(v.value_min(), -1024);
  EXPECT_EQ(v.value_max(), 2986);
  EXPECT_EQ(info.modality, "CT");
  EXPECT_EQ(info.description, "ProMED CT 0051");
  EXPECT_EQ(v.direction().column(1).y, -1);  // rows stored bottom-up: j runs anterior
  EXPECT_EQ(v.direction().column(2).z, 1);   // slice 0 is the skull base
  ASSERT_TRUE(info.default_window);
  EXPECT_DOUBLE_EQ(info.default_window->center, -18);
  EXPECT_DOUBLE_EQ(info.default_window->width, 406);
  // Same voxels as the shared raw slices of this CT, where those are present.
  const fs::path slice = test::shared_data_dir() / "ct_head_invesalius_0051" / "slices" / "ct0051.050";
  if (!test::shared_data_dir().empty()) {
    std::ifstream in(slice, std::ios::binary);
    std::vector<char> bytes(256 * 256 * 2);
    ASSERT_TRUE(in.read(bytes.data(), static_cast<std::streamsize>(bytes.size())));
    EXPECT_EQ(0, std::memcmp(v.bytes().data() + 50 * bytes.size(), bytes.data(), bytes.size()));
  }
}

}  // namespace
}  // namespace dasray
