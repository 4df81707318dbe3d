// MetaImage: hand-written .mha (attached) and .mhd (+ raw, slice series, LIST), zlib
// compression, orientation, byte order, and one test per bad-input case.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <bit>
#include <fstream>
#include <limits>
#include <sstream>

#include "dasray/io.h"
#include "io/zlib_deflate.h"
#include "io_test_support.h"
#include "test_support.h"

namespace dasray {
namespace {

using ::testing::HasSubstr;
using namespace test;

template <class T>
std::string sample_bytes(std::size_t count, bool big_endian) {
  std::string out;
  for (std::size_t i = 0; i < count; ++i) {
    const std::string big = big_endian_bytes(sample_value<T>(i));
    out += big_endian ? big : std::string(big.rbegin(), big.rend());
  }
  return out;
}

template <class T>
std::string met_type() {
  if constexpr (std::is_same_v<T, float>) return "MET_FLOAT";
  if constexpr (std::is_same_v<T, std::int16_t>) return "MET_SHORT";
  if constexpr (std::is_same_v<T, std::uint16_t>) return "MET_USHORT";
  if constexpr (std::is_same_v<T, std::uint8_t>) return "MET_UCHAR";
}

template <class T>
class MetaImageTyped : public ::testing::Test {};
using ScalarTypes = ::testing::Types<std::uint8_t, std::uint16_t, std::int16_t, float>;
TYPED_TEST_SUITE(MetaImageTyped, ScalarTypes);

TYPED_TEST(MetaImageTyped, AttachedBothByteOrdersRawAndZlib) {
  using T = TypeParam;
  const auto dir = test::temp_dir();
  for (bool msb : {false, true}) {
    for (bool compressed : {false, true}) {
      const std::string data = sample_bytes<T>(24, msb);
      const auto path = dir / (std::string(msb ? "msb" : "lsb") + (compressed ? "_z" : "") + ".mha");
      write_file(path, "ObjectType = Image\nNDims = 3\nDimSize = 4 3 2\nElementType = " + met_type<T>() +
                           "\nBinaryData = True\nBinaryDataByteOrderMSB = " + (msb ? "True" : "False") +
                           "\nCompressedData = " + (compressed ? "True" : "False") +
                           "\nElementDataFile = LOCAL\n" + (compressed ? zlib(data) : data));
      const Volume volume = read_metaimage(path);
      ASSERT_EQ(volume.type(), scalar_type_of<T>());
      ASSERT_EQ(volume.dims(), (Dims{4, 3, 2}));
      for (std::size_t i = 0; i < 24; ++i)
        EXPECT_EQ(volume.data<T>()[i], sample_value<T>(i)) << path.filename() << " voxel " << i;
    }
  }
}

TEST(MetaImageRead, MhdWithRawFileSpacingOffsetAndMatrix) {
  const auto dir = test::temp_dir();
  write_file(dir / "v.raw", counting_bytes(8, 3));
  write_file(dir / "v.mhd",
             "ObjectType = Image\r\nNDims = 3\r\nDimSize = 2 2 2\r\nElementType = MET_UCHAR\r\n"
             "ElementSpacing = 0.5 0.25 4\r\nOffset = 1 -2 3.5\r\nTransformMatrix = 1 0 0 0 -1 0 0 0 -1\r\n"
             "AnatomicalOrientation = RPS\r\nElementDataFile = v.raw\r\n");
  const Volume volume = read_metaimage(dir / "v.mhd");
  EXPECT_EQ(volume.value_min(), 3);
  EXPECT_EQ(volume.value_max(), 10);
  EXPECT_DOUBLE_EQ(volume.spacing_mm().y, 0.25);
  EXPECT_DOUBLE_EQ(volume.origin_mm().y, -2);
  EXPECT_EQ(volume.direction(), Mat3::from_columns({1, 0, 0}, {0, -1, 0}, {0, 0, -1}));
}

TEST(MetaImageRead, ElementSizeStandsInForSpacing) {
  const auto dir = test::temp_dir();
  write_file(dir / "v.mha", "NDims = 3\nDimSize = 1 1 1\nElementSize = 2 3 4\nElementType = MET_UCHAR\nElementDataFile = LOCAL\nA");
  const Volume volume = read_metaimage(dir / "v.mha");
  EXPECT_DOUBLE_EQ(volume.spacing_mm().z, 4);
  EXPECT_EQ(volume.value_at(0, 0, 0), 'A');
}

TEST(MetaImageRead, MatrixTriplesAreIndexAxes) {
  const auto dir = test::temp_dir();
  // Index x runs along world y, index y along world -x (the ITK column convention).
  write_file(dir / "v.mha",
             "NDims = 3\nDimSize = 1 1 1\nElementType = MET_UCHAR\nTransformMatrix = 0 1 0 -1 0 0 0 0 1\n"
             "ElementDataFile = LOCAL\nA");
  const Volume volume = read_metaimage(dir / "v.mha");
  EXPECT_EQ(volume.direction(), Mat3::from_columns({0, 1, 0}, {-1, 0, 0}, {0, 0, 1}));
}

TEST(MetaImageRead, ZlibWithCompressedDataSizeIgnoresTrailingBytes) {
  const auto dir = test::temp_dir();
  const std::string packed = zlib(counting_bytes(8, 50));
  write_file(dir / "v.mha", "NDims = 3\nDimSize = 2 2 2\nElementType = MET_UCHAR\nCompressedData = True\nCompressedDataSize = " +
                                std::to_string(packed.size()) + "\nElementDataFile = LOCAL\n" + packed + "trailing");
  EXPECT_EQ(read_metaimage(dir / "v.mha").value_max(), 57);
}

TEST(MetaImageRead, SliceSeriesPatternRelativeToHeader) {
  const auto dir = test::temp_dir();
  for (int k = 1; k <= 3; ++k) write_file(dir / "slices" / ("im" + std::to_string(k) + ".raw"), counting_bytes(4, 10 * static_cast<std::size_t>(k)));
  write_file(dir / "v.mhd", "NDims = 3\nDimSize = 2 2 3\nElementType = MET_UCHAR\nElementDataFile = slices/im%d.raw 1 3 1\n");
  const Volume volume = read_metaimage(dir / "v.mhd");
  EXPECT_EQ(volume.value_at(0, 0, 0), 10);
  EXPECT_EQ(volume.value_at(1, 1, 2), 33);
}

TEST(MetaImageRead, ListOfSliceFiles) {
  const auto dir = test::temp_dir();
  write_file(dir / "first.raw", counting_bytes(4, 0));
  write_file(dir / "second.raw", counting_bytes(4, 4));
  write_file(dir / "v.mhd", "NDims = 3\nDimSize = 2 2 2\nElementType = MET_UCHAR\nElementDataFile = LIST 2D\nfirst.raw\nsecond.raw\n");
  const Volume volume = read_metaimage(dir / "v.mhd");
  EXPECT_EQ(volume.value_at(1, 1, 1), 7);
}

TEST(MetaImageRead, HeaderSizeSkipsEachFile) {
  const auto dir = test::temp_dir();
  write_file(dir / "v.raw", "HDR" + counting_bytes(8, 20));
  write_file(dir / "v.mhd", "NDims = 3\nDimSize = 2 2 2\nElementType = MET_UCHAR\nHeaderSize = 3\nElementDataFile = v.raw\n");
  EXPECT_EQ(read_metaimage(dir / "v.mhd").value_min(), 20);
}

TEST(MetaImageRead, HeaderSizeMinusOneReadsTheEndOfTheFile) {
  const auto dir = test::temp_dir();
  write_file(dir / "v.raw", "an unknown header of any length" + counting_bytes(8, 40));
  write_file(dir / "v.mhd", "NDims = 3\nDimSize = 2 2 2\nElementType = MET_UCHAR\nHeaderSize = -1\nElementDataFile = v.raw\n");
  EXPECT_EQ(read_metaimage(dir / "v.mhd").value_min(), 40);
}

// ---- bad input: one test per case, each checking the message ----

Error mha_error(const std::string& header_text, const std::string& data = counting_bytes(8)) {
  const auto dir = test::temp_dir();
  write_file(dir / "bad.mha", header_text + data);
  return error_from([&] { read_metaimage(dir / "bad.mha"); });
}

const std::string kHead = "NDims = 3\nDimSize = 2 2 2\n";

TEST(MetaImageBadInput, MissingElementDataFile) {
  const Error e = mha_error(kHead + "ElementType = MET_UCHAR\n", "");
  EXPECT_EQ(e.kind(), ErrorKind::format);
  EXPECT_THAT(e.what(), HasSubstr("bad.mha: field 'ElementDataFile' is missing"));
}

TEST(MetaImageBadInput, LineWithoutEquals) {
  const Error e = mha_error("NDims 3\n");
  EXPECT_THAT(e.what(), HasSubstr("header line 1 'NDims 3' is not 'Key = Value'"));
}

TEST(MetaImageBadInput, NotAnImage) {
  const Error e = mha_error("ObjectType = Tube\n" + kHead + "ElementType = MET_UCHAR\nElementDataFile = LOCAL\n");
  EXPECT_EQ(e.kind(), ErrorKind::unsupported);
  EXPECT_THAT(e.what(), HasSubstr("'ObjectType' is 'Tube', expected Image"));
}

TEST(MetaImageBadInput, TwoDimensionalImage) {
  const Error e = mha_error("NDims = 2\nDimSize = 2 2\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n");
  EXPECT_EQ(e.kind(), ErrorKind::unsupported);
  EXPECT_THAT(e.what(), HasSubstr("'NDims' is '2', expected 3"));
}

TEST(MetaImageBadInput, DimSizeNonNumeric) {
  const Error e = mha_error("NDims = 3\nDimSize = 2 2 x\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n");
  EXPECT_EQ(e.kind(), ErrorKind::format);
  EXPECT_THAT(e.what(), HasSubstr("'DimSize' value 'x' is not an integer"));
}

TEST(MetaImageBadInput, DimSizeZero) {
  const Error e = mha_error("NDims = 3\nDimSize = 2 2 0\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n");
  EXPECT_EQ(e.kind(), ErrorKind::format);
  EXPECT_THAT(e.what(), HasSubstr("'DimSize' value 0 on axis z, expected a positive integer"));
}

TEST(MetaImageBadInput, DoubleElementTypeIsUnsupported) {
  const Error e = mha_error(kHead + "ElementType = MET_DOUBLE\nElementDataFile = LOCAL\n");
  EXPECT_EQ(e.kind(), ErrorKind::unsupported);
  EXPECT_THAT(e.what(), HasSubstr("'ElementType' is 'MET_DOUBLE', expected MET_UCHAR, MET_SHORT, MET_USHORT or MET_FLOAT"));
}

TEST(MetaImageBadInput, MultiChannelIsUnsupported) {
  const Error e = mha_error(kHead + "ElementNumberOfChannels = 3\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n");
  EXPECT_EQ(e.kind(), ErrorKind::unsupported);
  EXPECT_THAT(e.what(), HasSubstr("'ElementNumberOfChannels' is '3', expected 1"));
}

TEST(MetaImageBadInput, AsciiDataIsUnsupported) {
  const Error e = mha_error(kHead + "BinaryData = False\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n");
  EXPECT_EQ(e.kind(), ErrorKind::unsupported);
  EXPECT_THAT(e.what(), HasSubstr("'BinaryData' is False"));
}

TEST(MetaImageBadInput, BadBoolean) {
  const Error e = mha_error(kHead + "ElementType = MET_UCHAR\nCompressedData = Maybe\nElementDataFile = LOCAL\n");
  EXPECT_THAT(e.what(), HasSubstr("'CompressedData' is 'Maybe', expected True or False"));
}

TEST(MetaImageBadInput, SpacingWithTwoValues) {
  const Error e = mha_error(kHead + "ElementSpacing = 1 1\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n");
  EXPECT_THAT(e.what(), HasSubstr("'ElementSpacing' has 2 values, expected 3"));
}

TEST(MetaImageBadInput, NegativeSpacing) {
  const Error e = mha_error(kHead + "ElementSpacing = 1 -1 1\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n");
  EXPECT_THAT(e.what(), HasSubstr("'ElementSpacing' value -1.000000 on axis y, expected a finite positive number"));
}

TEST(MetaImageBadInput, TransformMatrixNotOrthogonal) {
  const Error e = mha_error(kHead + "TransformMatrix = 1 0 0 1 1 0 0 0 1\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n");
  EXPECT_EQ(e.kind(), ErrorKind::unsupported);
  EXPECT_THAT(e.what(), HasSubstr("'TransformMatrix' axes x and y are not orthogonal"));
}

TEST(MetaImageBadInput, TruncatedLocalData) {
  const Error e = mha_error(kHead + "ElementType = MET_UCHAR\nElementDataFile = LOCAL\n", counting_bytes(3));
  EXPECT_EQ(e.kind(), ErrorKind::format);
  EXPECT_THAT(e.what(), HasSubstr("bad.mha: voxel data is truncated: it holds 3 bytes, expected 8"));
}

TEST(MetaImageBadInput, ZlibGarbage) {
  const Error e = mha_error(kHead + "ElementType = MET_UCHAR\nCompressedData = True\nElementDataFile = LOCAL\n", "garbage!");
  EXPECT_EQ(e.kind(), ErrorKind::format);
  EXPECT_THAT(e.what(), HasSubstr("compressed data is corrupt (zlib: incorrect header check)"));
}

TEST(MetaImageBadInput, ZlibTruncated) {
  const std::string packed = zlib(counting_bytes(8));
  const Error e = mha_error(kHead + "ElementType = MET_UCHAR\nCompressedData = True\nElementDataFile = LOCAL\n",
                            packed.substr(0, packed.size() - 3));
  EXPECT_THAT(e.what(), HasSubstr("compressed data is truncated"));
}

TEST(MetaImageBadInput, CompressedDataSizeLargerThanTheFile) {
  const Error e = mha_error(kHead + "ElementType = MET_UCHAR\nCompressedData = True\nCompressedDataSize = 5000\nElementDataFile = LOCAL\n",
                            zlib(counting_bytes(8)));
  EXPECT_THAT(e.what(), HasSubstr("'CompressedDataSize' is 5000 but voxel data has only"));
}

TEST(MetaImageBadInput, HeaderSizeBelowMinusOne) {
  const Error e = mha_error(kHead + "ElementType = MET_UCHAR\nHeaderSize = -2\nElementDataFile = LOCAL\n");
  EXPECT_THAT(e.what(), HasSubstr("'HeaderSize' is -2, expected -1 (data at the end) or 0 or more"));
}

TEST(MetaImageBadInput, MissingRawFileIsIoError) {
  const auto dir = test::temp_dir();
  write_file(dir / "v.mhd", kHead + "ElementType = MET_UCHAR\nElementDataFile = gone.raw\n");
  const Error e = error_from([&] { read_metaimage(dir / "v.mhd"); });
  EXPECT_EQ(e.kind(), ErrorKind::io);
  EXPECT_THAT(e.what(), HasSubstr("gone.raw: cannot open data file named by"));
}

TEST(MetaImageBadInput, SeriesCountDoesNotMatchDimSize) {
  const Error e = mha_error(kHead + "ElementType = MET_UCHAR\nElementDataFile = s%03d.raw 0 4 1\n");
  EXPECT_THAT(e.what(), HasSubstr("'ElementDataFile' names 5 files, expected 2 for DimSize 2 2 2"));
}

TEST(MetaImageBadInput, RawFileSizeDoesNotMatchDimSize) {
  const auto dir = test::temp_dir();
  write_file(dir / "v.raw", counting_bytes(16));
  write_file(dir / "v.mhd", kHead + "ElementType = MET_UCHAR\nElementDataFile = v.raw\n");
  const Error e = error_from([&] { read_metaimage(dir / "v.mhd"); });
  EXPECT_THAT(e.what(), HasSubstr("v.raw' holds 16 bytes, expected 8 (sizes or type do not match the file)"));
}

TEST(MetaImageBadInput, AbsurdDimSizeHitsTheMemoryGuard) {
  const Error e = mha_error("NDims = 3\nDimSize = 300000 300000 300000\nElementType = MET_SHORT\nElementDataFile = LOCAL\n");
  EXPECT_EQ(e.kind(), ErrorKind::memory);
  EXPECT_THAT(e.what(), HasSubstr("bad.mha: volume 300000 x 300000 x 300000 int16 needs"));
}

TEST(MetaImageBadInput, NanFloatVoxel) {
  const std::string nan = big_endian_bytes(std::numeric_limits<float>::quiet_NaN());
  const Error e = mha_error("NDims = 3\nDimSize = 1 1 1\nElementType = MET_FLOAT\nElementByteOrderMSB = True\nElementDataFile = LOCAL\n", nan);
  EXPECT_EQ(e.kind(), ErrorKind::format);
  EXPECT_THAT(e.what(), HasSubstr("bad.mha: voxel 0 is NaN or infinite"));
}

}  // namespace
}  // namespace dasray
