// Raw volumes: read_raw with a layout, the JSON sidecar, write_raw round trips, bad input.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>

#include "dasray/io.h"
#include "io_test_support.h"
#include "test_support.h"

namespace dasray {
namespace {

using ::testing::HasSubstr;
using namespace test;

template <class T>
Volume sample_volume(Dims dims) {
  Volume volume(dims, scalar_type_of<T>(), {0.5, 0.75, 2.0}, {-10, 5, 3.25});
  for (std::size_t i = 0; i < static_cast<std::size_t>(dims.voxel_count()); ++i) volume.data<T>()[i] = sample_value<T>(i);
  volume.update_range();
  return volume;
}

template <class T>
class RawTyped : public ::testing::Test {};
using ScalarTypes = ::testing::Types<std::uint8_t, std::uint16_t, std::int16_t, float>;
TYPED_TEST_SUITE(RawTyped, ScalarTypes);

TYPED_TEST(RawTyped, WriteThenReadThroughSidecarRoundTrips) {
  using T = TypeParam;
  const auto dir = test::temp_dir();
  const Volume original = sample_volume<T>({5, 4, 3});
  write_raw(dir / "v.raw", original);
  ASSERT_TRUE(std::filesystem::exists(dir / "v.raw.json"));

  const RawLayout layout = read_raw_sidecar(dir / "v.raw.json");
  EXPECT_EQ(layout.dims, (Dims{5, 4, 3}));
  EXPECT_EQ(layout.type, scalar_type_of<T>());
  EXPECT_EQ(layout.endian, Endian::little);

  const Volume read = read_volume(dir / "v.raw");
  EXPECT_EQ(read.dims(), original.dims());
  EXPECT_EQ(read.type(), original.type());
  EXPECT_DOUBLE_EQ(read.spacing_mm().z, 2.0);
  EXPECT_DOUBLE_EQ(read.origin_mm().x, -10);
  EXPECT_DOUBLE_EQ(read.origin_mm().z, 3.25);
  EXPECT_DOUBLE_EQ(read.value_min(), original.value_min());
  EXPECT_DOUBLE_EQ(read.value_max(), original.value_max());
  ASSERT_EQ(read.bytes().size(), original.bytes().size());
  EXPECT_EQ(std::memcmp(read.bytes().data(), original.bytes().data(), read.bytes().size()), 0);
}

// The sidecar keeps the direction cosines: a y-flipped scan (as NRRD "space directions" with a
// negative y) must not come back mirrored.
TEST(Raw, SidecarRoundTripsTheDirectionCosines) {
  const auto dir = test::temp_dir();
  Volume original = sample_volume<std::int16_t>({4, 3, 2});
  original.set_direction(Mat3::from_columns({0, 1, 0}, {-1, 0, 0}, {0, 0, 1}));
  write_raw(dir / "d.raw", original);
  const Volume read = read_volume(dir / "d.raw");
  EXPECT_EQ(read.direction(), original.direction());
  const RawLayout plain = read_raw_sidecar(dir / "d.raw.json");
  EXPECT_EQ(plain.direction, original.direction());
}

TEST(Raw, SidecarRefusesASkewedDirection) {
  const auto dir = test::temp_dir();
  std::ofstream(dir / "s.raw.json") << R"({"dims":[1,1,1],"type":"uint8","direction":[[1,0,0],[1,1,0],[0,0,1]]})";
  std::ofstream(dir / "s.raw") << "x";
  EXPECT_THROW(read_volume(dir / "s.raw"), Error);
}

TYPED_TEST(RawTyped, ReadsHandWrittenBigAndLittleEndian) {
  using T = TypeParam;
  const auto dir = test::temp_dir();
  std::string big, little;
  for (std::size_t i = 0; i < 24; ++i) {
    big += big_endian_bytes(sample_value<T>(i));
    little += little_endian_bytes(sample_value<T>(i));
  }
  write_file(dir / "big.raw", big);
  write_file(dir / "little.raw", little);
  RawLayout layout;
  layout.dims = {4, 3, 2};
  layout.type = scalar_type_of<T>();
  layout.endian = Endian::big;
  const Volume from_big = read_raw(dir / "big.raw", layout);
  layout.endian = Endian::little;
  const Volume from_little = read_raw(dir / "little.raw", layout);
  for (std::size_t i = 0; i < 24; ++i) {
    EXPECT_EQ(from_big.data<T>()[i], sample_value<T>(i)) << "voxel " << i;
    EXPECT_EQ(from_little.data<T>()[i], sample_value<T>(i)) << "voxel " << i;
  }
}

TEST(RawRead, SkipsHeaderBytesAndKeepsLayoutGeometry) {
  const auto dir = test::temp_dir();
  write_file(dir / "h.dat", std::string("HEADER") + std::string("\x01\x02\x03\x04\x05\x06\x07\x08", 8));
  RawLayout layout;
  layout.dims = {2, 2, 2};
  layout.header_bytes = 6;
  layout.spacing_mm = {1, 2, 3};
  layout.origin_mm = {4, 5, 6};
  const Volume volume = read_raw(dir / "h.dat", layout);
  EXPECT_EQ(volume.value_at(0, 0, 0), 1);
  EXPECT_EQ(volume.value_at(1, 1, 1), 8);
  EXPECT_EQ(volume.value_min(), 1);
  EXPECT_EQ(volume.value_max(), 8);
  EXPECT_DOUBLE_EQ(volume.spacing_mm().y, 2);
  EXPECT_DOUBLE_EQ(volume.origin_mm().z, 6);
}

TEST(RawRead, SidecarReadsEveryField) {
  const auto dir = test::temp_dir();
  write_file(dir / "s.json",
             R"({"dims":[256,256,108],"type":"short","spacing":[0.5,0.5,1.5],"endian":"big","header_bytes":12,)"
             R"("origin":[1,2,3]})");
  const RawLayout layout = read_raw_sidecar(dir / "s.json");
  EXPECT_EQ(layout.dims, (Dims{256, 256, 108}));
  EXPECT_EQ(layout.type, ScalarType::int16);
  EXPECT_DOUBLE_EQ(layout.spacing_mm.z, 1.5);
  EXPECT_DOUBLE_EQ(layout.origin_mm.y, 2);
  EXPECT_EQ(layout.endian, Endian::big);
  EXPECT_EQ(layout.header_bytes, 12u);
}

// ---- bad input: one test per case, each checking the message ----

RawLayout layout_2x2x2(ScalarType type = ScalarType::uint8) {
  RawLayout layout;
  layout.dims = {2, 2, 2};
  layout.type = type;
  return layout;
}

TEST(RawBadInput, TruncatedFileNamesSizes) {
  const auto dir = test::temp_dir();
  write_file(dir / "t.raw", std::string(7, '\0'));
  const Error e = error_from([&] { read_raw(dir / "t.raw", layout_2x2x2()); });
  EXPECT_EQ(e.kind(), ErrorKind::format);
  EXPECT_THAT(e.what(), HasSubstr("t.raw: voxel data is truncated: it holds 7 bytes, expected 8"));
}

TEST(RawBadInput, FileLargerThanDims) {
  const auto dir = test::temp_dir();
  write_file(dir / "big.raw", std::string(9, '\0'));
  const Error e = error_from([&] { read_raw(dir / "big.raw", layout_2x2x2()); });
  EXPECT_EQ(e.kind(), ErrorKind::format);
  EXPECT_THAT(e.what(), HasSubstr("holds 9 bytes, expected 8 (sizes or type do not match the file)"));
}

TEST(RawBadInput, HeaderBytesPastEndOfFile) {
  const auto dir = test::temp_dir();
  write_file(dir / "h.raw", std::string(8, '\0'));
  RawLayout layout = layout_2x2x2();
  layout.header_bytes = 100;
  const Error e = error_from([&] { read_raw(dir / "h.raw", layout); });
  EXPECT_THAT(e.what(), HasSubstr("is truncated"));
}

TEST(RawBadInput, MissingFileIsIoError) {
  const auto dir = test::temp_dir();
  const Error e = error_from([&] { read_raw(dir / "absent.raw", layout_2x2x2()); });
  EXPECT_EQ(e.kind(), ErrorKind::io);
  EXPECT_THAT(e.what(), HasSubstr("absent.raw: cannot open"));
  EXPECT_THAT(e.what(), HasSubstr("No such file"));
}

TEST(RawBadInput, FolderInsteadOfFileIsIoError) {
  const auto dir = test::temp_dir();
  const Error e = error_from([&] { read_raw(dir, layout_2x2x2()); });
  EXPECT_EQ(e.kind(), ErrorKind::io);
  EXPECT_THAT(e.what(), HasSubstr("it is a folder"));
}

TEST(RawBadInput, ZeroDimFromCallerIsArgumentError) {
  const auto dir = test::temp_dir();
  write_file(dir / "z.raw", "");
  RawLayout layout = layout_2x2x2();
  layout.dims.y = 0;
  const Error e = error_from([&] { read_raw(dir / "z.raw", layout); });
  EXPECT_EQ(e.kind(), ErrorKind::argument);
  EXPECT_THAT(e.what(), HasSubstr("z.raw: volume dims 2 x 0 x 2 uint8: every dimension must be positive"));
}

TEST(RawBadInput, AbsurdDimsHitTheMemoryGuardBeforeAllocating) {
  const auto dir = test::temp_dir();
  write_file(dir / "a.raw", std::string(8, '\0'));
  RawLayout layout = layout_2x2x2(ScalarType::float32);
  layout.dims = {1 << 20, 1 << 20, 1 << 20};
  const Error e = error_from([&] { read_raw(dir / "a.raw", layout); });
  EXPECT_EQ(e.kind(), ErrorKind::memory);
  EXPECT_THAT(e.what(), HasSubstr("a.raw: volume 1048576 x 1048576 x 1048576 float32"));
}

TEST(RawBadInput, DimsProductOverflow) {
  const auto dir = test::temp_dir();
  write_file(dir / "o.raw", std::string(8, '\0'));
  RawLayout layout = layout_2x2x2();
  layout.dims = {std::int64_t{1} << 40, std::int64_t{1} << 40, 4};
  const Error e = error_from([&] { read_raw(dir / "o.raw", layout); });
  EXPECT_EQ(e.kind(), ErrorKind::memory);
  EXPECT_THAT(e.what(), HasSubstr("byte size overflows"));
}

TEST(RawBadInput, NanFloatVoxel) {
  const auto dir = test::temp_dir();
  std::string bytes;
  for (int i = 0; i < 8; ++i) bytes += little_endian_bytes(i == 5 ? std::numeric_limits<float>::quiet_NaN() : 1.0f);
  write_file(dir / "nan.raw", bytes);
  const Error e = error_from([&] { read_raw(dir / "nan.raw", layout_2x2x2(ScalarType::float32)); });
  EXPECT_EQ(e.kind(), ErrorKind::format);
  EXPECT_THAT(e.what(), HasSubstr("nan.raw: voxel 5 is NaN or infinite"));
}

TEST(RawBadInput, SidecarNotJson) {
  const auto dir = test::temp_dir();
  write_file(dir / "s.json", "{\"dims\": [1, 2,");
  const Error e = error_from([&] { read_raw_sidecar(dir / "s.json"); });
  EXPECT_EQ(e.kind(), ErrorKind::format);
  EXPECT_THAT(e.what(), HasSubstr("s.json: is not valid JSON"));
}

TEST(RawBadInput, SidecarMissingDims) {
  const auto dir = test::temp_dir();
  write_file(dir / "s.json", R"({"type":"uint8"})");
  const Error e = error_from([&] { read_raw_sidecar(dir / "s.json"); });
  EXPECT_THAT(e.what(), HasSubstr("s.json: 'dims' is missing"));
}

TEST(RawBadInput, SidecarTwoDims) {
  const auto dir = test::temp_dir();
  write_file(dir / "s.json", R"({"dims":[4,4],"type":"uint8"})");
  const Error e = error_from([&] { read_raw_sidecar(dir / "s.json"); });
  EXPECT_THAT(e.what(), HasSubstr("'dims' is '[4,4]', expected 3 positive integers"));
}

TEST(RawBadInput, SidecarNegativeDim) {
  const auto dir = test::temp_dir();
  write_file(dir / "s.json", R"({"dims":[4,-4,4],"type":"uint8"})");
  const Error e = error_from([&] { read_raw_sidecar(dir / "s.json"); });
  EXPECT_EQ(e.kind(), ErrorKind::format);
  EXPECT_THAT(e.what(), HasSubstr("'dims' value -4 on axis y, expected a positive integer"));
}

TEST(RawBadInput, SidecarNonNumericDim) {
  const auto dir = test::temp_dir();
  write_file(dir / "s.json", R"({"dims":[4,"four",4],"type":"uint8"})");
  const Error e = error_from([&] { read_raw_sidecar(dir / "s.json"); });
  EXPECT_THAT(e.what(), HasSubstr("'dims' value '\"four\"' is not an integer"));
}

TEST(RawBadInput, SidecarOverflowingDim) {
  const auto dir = test::temp_dir();
  write_file(dir / "s.json", R"({"dims":[4,18446744073709551615,4],"type":"uint8"})");
  const Error e = error_from([&] { read_raw_sidecar(dir / "s.json"); });
  EXPECT_THAT(e.what(), HasSubstr("overflows a 64-bit integer"));
}

TEST(RawBadInput, SidecarUnknownType) {
  const auto dir = test::temp_dir();
  write_file(dir / "s.json", R"({"dims":[4,4,4],"type":"double"})");
  const Error e = error_from([&] { read_raw_sidecar(dir / "s.json"); });
  EXPECT_EQ(e.kind(), ErrorKind::unsupported);
  EXPECT_THAT(e.what(), HasSubstr("s.json: 'type' is 'double', expected uint8, uint16, int16 or float32"));
}

TEST(RawBadInput, SidecarZeroSpacing) {
  const auto dir = test::temp_dir();
  write_file(dir / "s.json", R"({"dims":[4,4,4],"type":"uint8","spacing":[1,0,1]})");
  const Error e = error_from([&] { read_raw_sidecar(dir / "s.json"); });
  EXPECT_EQ(e.kind(), ErrorKind::format);
  EXPECT_THAT(e.what(), HasSubstr("'spacing' value 0.000000 on axis y, expected a finite positive number"));
}

TEST(RawBadInput, SidecarBadEndian) {
  const auto dir = test::temp_dir();
  write_file(dir / "s.json", R"({"dims":[4,4,4],"type":"uint8","endian":"middle"})");
  const Error e = error_from([&] { read_raw_sidecar(dir / "s.json"); });
  EXPECT_THAT(e.what(), HasSubstr("'endian' is 'middle', expected \"little\" or \"big\""));
}

TEST(RawBadInput, SidecarNegativeHeaderBytes) {
  const auto dir = test::temp_dir();
  write_file(dir / "s.json", R"({"dims":[4,4,4],"type":"uint8","header_bytes":-3})");
  const Error e = error_from([&] { read_raw_sidecar(dir / "s.json"); });
  EXPECT_THAT(e.what(), HasSubstr("'header_bytes' is -3, expected 0 or more"));
}

TEST(RawBadInput, WritingAnEmptyVolume) {
  const auto dir = test::temp_dir();
  const Error e = error_from([&] { write_raw(dir / "e.raw", Volume{}); });
  EXPECT_EQ(e.kind(), ErrorKind::argument);
  EXPECT_THAT(e.what(), HasSubstr("cannot write an empty volume"));
  EXPECT_FALSE(std::filesystem::exists(dir / "e.raw"));
}

}  // namespace
}  // namespace dasray
