// The DICOM reader's child-to-parent reply (src/io_medical/dicom_wire.cpp): series and decoded
// file metadata survive the bytes field for field, and a reply cut anywhere, with a forged count
// or with pixels outside the shared buffer, is refused with one line instead of read past.
#include <gtest/gtest.h>

#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "io_medical/dicom_internal.h"
#include "io_test_support.h"

namespace dasray::dicom_detail {
namespace {

std::vector<Series> two_series() {
  Series a;
  a.uid = "1.2.3.4.1";
  a.frame_count = 3;
  for (int i = 0; i < 2; ++i) {
    ScannedFile f;
    f.path = "/scan/a" + std::to_string(i) + ".dcm";
    f.series_uid = a.uid;
    f.modality = "MR";
    f.rows = 512, f.columns = 256, f.frames = 1 + i;
    a.files.push_back(f);
  }
  a.files[0].description = std::string("T1 with a \0 inside", 18);  // lengths, not terminators
  Series b;
  b.uid = "";  // files without a SeriesInstanceUID group under the empty one
  b.frame_count = 1;
  b.files.push_back({"/scan/b.dcm", "", "", "CT", 3, 4, 1});
  return {a, b};
}

void expect_same(const std::vector<Series>& x, const std::vector<Series>& y) {
  ASSERT_EQ(x.size(), y.size());
  for (std::size_t s = 0; s < x.size(); ++s) {
    EXPECT_EQ(x[s].uid, y[s].uid);
    EXPECT_EQ(x[s].frame_count, y[s].frame_count);
    ASSERT_EQ(x[s].files.size(), y[s].files.size());
    for (std::size_t i = 0; i < x[s].files.size(); ++i) {
      const ScannedFile &a = x[s].files[i], &b = y[s].files[i];
      EXPECT_EQ(a.path, b.path);
      EXPECT_EQ(a.series_uid, b.series_uid);
      EXPECT_EQ(a.description, b.description);
      EXPECT_EQ(a.modality, b.modality);
      EXPECT_EQ(a.rows, b.rows);
      EXPECT_EQ(a.columns, b.columns);
      EXPECT_EQ(a.frames, b.frames);
    }
  }
}

constexpr const char* kMalformed = "DICOM reader process: malformed reply (internal error)";

TEST(DicomWire, SeriesSurviveTheBytesFieldForField) {
  const std::vector<Series> series = two_series();
  expect_same(decode_series(encode_series(series)), series);
  EXPECT_TRUE(decode_series(encode_series({})).empty());
}

TEST(DicomWire, ASeriesReplyCutAnywhereIsRefused) {
  const std::string bytes = encode_series(two_series());
  for (std::size_t n = 0; n < bytes.size(); ++n) {
    const Error e = test::error_from([&] { decode_series(bytes.substr(0, n)); });
    EXPECT_EQ(std::string(e.what()), kMalformed) << "cut at " << n;
    EXPECT_EQ(e.kind(), ErrorKind::format);
  }
}

TEST(DicomWire, ForgedCountsAndLengthsAreBoundedByTheBytesLeft) {
  std::string bytes = encode_series(two_series());
  // The series count, then the first UID's length: each set to 2^64 - 1.
  for (std::size_t at : {std::size_t(0), std::size_t(8)}) {
    std::string forged = bytes;
    std::memset(forged.data() + at, 0xff, 8);
    EXPECT_EQ(std::string(test::error_from([&] { decode_series(forged); }).what()), kMalformed) << at;
  }
}

FileImage decoded_file(std::size_t offset) {
  FileImage f;
  f.path = "/scan/a0.dcm";
  f.columns = 4, f.rows = 3, f.frames = 2;
  f.scalar = gdcm::PixelFormat::INT16;
  f.bits_stored = 12, f.is_signed = true, f.samples = 1, f.monochrome1 = true;
  f.row_dir = {0.6, 0.8, 0}, f.col_dir = {0, 0, -1}, f.origin = {-100.25, 3.5, 1e-300};
  f.has_position = true;
  f.frame_positions = {{1, 2, 3}, {4, 5, 6}};
  f.spacing_x = 0.7, f.spacing_y = 0.6, f.spacing_z = 2.5, f.slope = 1.5, f.intercept = -1024;
  f.window = WindowLevel{40, 400};
  f.pixel_offset = offset, f.pixel_bytes = 4 * 3 * 2 * 2;
  return f;
}

TEST(DicomWire, DecodedFilesSurviveAndPointIntoTheSharedBuffer) {
  const std::vector<Series> series = two_series();
  std::vector<FileImage> files = {decoded_file(0), decoded_file(4096)};
  files[1].window.reset();
  files[1].frame_positions.clear();
  const std::vector<char> pixels(8192);
  Series back_series;
  const std::vector<FileImage> back =
      decode_files(encode_files(series[0], files), back_series, pixels.data(), pixels.size());
  expect_same({back_series}, {series[0]});
  ASSERT_EQ(back.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    const FileImage &a = files[i], &b = back[i];
    EXPECT_EQ(b.path, a.path);
    EXPECT_EQ(b.columns, a.columns);
    EXPECT_EQ(b.rows, a.rows);
    EXPECT_EQ(b.frames, a.frames);
    EXPECT_EQ(b.scalar, a.scalar);
    EXPECT_EQ(b.bits_stored, a.bits_stored);
    EXPECT_EQ(b.is_signed, a.is_signed);
    EXPECT_EQ(b.samples, a.samples);
    EXPECT_EQ(b.monochrome1, a.monochrome1);
    for (int c = 0; c < 3; ++c) {
      EXPECT_EQ(b.row_dir[c], a.row_dir[c]);
      EXPECT_EQ(b.col_dir[c], a.col_dir[c]);
      EXPECT_EQ(b.origin[c], a.origin[c]);
    }
    EXPECT_EQ(b.has_position, a.has_position);
    ASSERT_EQ(b.frame_positions.size(), a.frame_positions.size());
    for (std::size_t p = 0; p < a.frame_positions.size(); ++p) EXPECT_EQ(b.frame_positions[p].z, a.frame_positions[p].z);
    EXPECT_EQ(b.spacing_x, a.spacing_x);
    EXPECT_EQ(b.spacing_y, a.spacing_y);
    EXPECT_EQ(b.spacing_z, a.spacing_z);
    EXPECT_EQ(b.slope, a.slope);
    EXPECT_EQ(b.intercept, a.intercept);
    EXPECT_EQ(b.window.has_value(), a.window.has_value());
    EXPECT_EQ(b.pixels, pixels.data() + a.pixel_offset);
  }
  EXPECT_EQ(back[0].window->width, 400);
}

TEST(DicomWire, AFilesReplyCutAnywhereOrPointingOutsideTheBufferIsRefused) {
  const Series series = two_series()[0];
  const std::vector<char> pixels(100);
  Series out;
  const std::string bytes = encode_files(series, {decoded_file(0)});
  for (std::size_t n = 0; n < bytes.size(); ++n)
    EXPECT_EQ(std::string(test::error_from([&] { decode_files(bytes.substr(0, n), out, pixels.data(), pixels.size()); }).what()),
              kMalformed)
        << "cut at " << n;

  const auto refused = [&](FileImage f, std::size_t buffer) {
    const std::string reply = encode_files(series, {f});
    return std::string(test::error_from([&] { decode_files(reply, out, pixels.data(), buffer); }).what());
  };
  const std::string outside = "/scan/a0.dcm: DICOM reader process: pixels outside the shared buffer (internal error)";
  EXPECT_EQ(refused(decoded_file(0), 47), outside);   // one byte short
  EXPECT_EQ(refused(decoded_file(53), 100), outside);  // runs past the end
  EXPECT_EQ(refused(decoded_file(std::numeric_limits<std::size_t>::max()), 100), outside);
  FileImage wrong_size = decoded_file(0);
  wrong_size.pixel_bytes = 46;  // not columns x rows x frames x 2
  EXPECT_EQ(refused(wrong_size, 100), outside);
  FileImage overflow = decoded_file(0);
  overflow.columns = overflow.rows = std::int64_t(1) << 32;  // the product wraps
  EXPECT_EQ(refused(overflow, 100), outside);
  FileImage negative = decoded_file(0);
  negative.frames = -2;
  EXPECT_EQ(refused(negative, 100), outside);
  // The buffer exactly as large as the pixels is enough.
  EXPECT_NO_THROW(decode_files(encode_files(series, {decoded_file(52)}), out, pixels.data(), 100));
}

}  // namespace
}  // namespace dasray::dicom_detail
