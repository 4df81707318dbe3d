// NRRD: write_nrrd round trips, hand-written attached and detached headers (single file,
// "FORMAT MIN MAX STEP", LIST), orientation, and one test per bad-input case.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <bit>
#include <cstring>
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
std::string sample_bytes(std::size_t count, Endian endian) {
  std::string out;
  for (std::size_t i = 0; i < count; ++i)
    out += endian == Endian::big ? big_endian_bytes(sample_value<T>(i)) : little_endian_bytes(sample_value<T>(i));
  return out;
}

template <class T>
std::string nrrd_type_name() {
  if constexpr (std::is_same_v<T, float>) return "float";
  if constexpr (std::is_same_v<T, std::int16_t>) return "short";
  if constexpr (std::is_same_v<T, std::uint16_t>) return "unsigned short";
  if constexpr (std::is_same_v<T, std::uint8_t>) return "uchar";
}

template <class T>
class NrrdTyped : public ::testing::Test {};
using ScalarTypes = ::testing::Types<std::uint8_t, std::uint16_t, std::int16_t, float>;
TYPED_TEST_SUITE(NrrdTyped, ScalarTypes);

TYPED_TEST(NrrdTyped, WriteThenReadRoundTripsRawAndGzip) {
  using T = TypeParam;
  const auto dir = test::temp_dir();
  Volume original({6, 5, 4}, scalar_type_of<T>(), {0.25, 0.5, 3.0}, {-12.5, 7, 1e-3});
  // Axes permuted with one flip: x along -y world, y along +x, z along +z.
  original.set_direction(Mat3::from_columns({0, -1, 0}, {1, 0, 0}, {0, 0, 1}));
  for (std::size_t i = 0; i < 120; ++i) original.data<T>()[i] = sample_value<T>(i);
  original.update_range();
  for (bool gzip : {false, true}) {
    const auto path = dir / (gzip ? "g.nrrd" : "r.nrrd");
    write_nrrd(path, original, gzip);
    EXPECT_THAT(read_file(path), HasSubstr(gzip ? "encoding: gzip" : "encoding: raw"));
    const Volume read = read_nrrd(path);
    EXPECT_EQ(read.dims(), original.dims());
    EXPECT_EQ(read.type(), original.type());
    for (int axis = 0; axis < 3; ++axis) {
      EXPECT_NEAR(read.spacing_mm()[axis], original.spacing_mm()[axis], 1e-12) << "axis " << axis;
      EXPECT_DOUBLE_EQ(read.origin_mm()[axis], original.origin_mm()[axis]) << "axis " << axis;
      for (int row = 0; row < 3; ++row)
        EXPECT_NEAR(read.direction().m[row][axis], original.direction().m[row][axis], 1e-12);
    }
    EXPECT_DOUBLE_EQ(read.value_min(), original.value_min());
    EXPECT_DOUBLE_EQ(read.value_max(), original.value_max());
    ASSERT_EQ(read.bytes().size(), original.bytes().size());
    EXPECT_EQ(std::memcmp(read.bytes().data(), original.bytes().data(), read.bytes().size()), 0) << "gzip " << gzip;
  }
}

TYPED_TEST(NrrdTyped, ReadsHandWrittenBigAndLittleEndianAttached) {
  using T = TypeParam;
  const auto dir = test::temp_dir();
  for (Endian endian : {Endian::big, Endian::little}) {
    const std::string name = endian == Endian::big ? "big" : "little";
    for (bool gzipped : {false, true}) {
      const std::string data = sample_bytes<T>(24, endian);
      const auto path = dir / (name + (gzipped ? "_gz" : "") + ".nrrd");
      write_file(path, "NRRD0004\ntype: " + nrrd_type_name<T>() + "\ndimension: 3\nsizes: 4 3 2\nendian: " + name +
                           "\nencoding: " + (gzipped ? "gzip" : "raw") + "\n\n" + (gzipped ? gzip(data) : data));
      const Volume volume = read_nrrd(path);
      ASSERT_EQ(volume.type(), scalar_type_of<T>());
      for (std::size_t i = 0; i < 24; ++i)
        EXPECT_EQ(volume.data<T>()[i], sample_value<T>(i)) << path.filename() << " voxel " << i;
    }
  }
}

TEST(NrrdRead, DetachedSingleFileWithLineAndByteSkip) {
  const auto dir = test::temp_dir();
  write_file(dir / "data" / "v.raw", "line one\nline two\nXYZ" + counting_bytes(8));
  write_file(dir / "v.nhdr",
             "NRRD0005\n# comment\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nspacings: 0.5 1 2\n"
             "encoding: raw\nsome key:=some value\nline skip: 2\nbyte skip: 3\ndata file: data/v.raw\n");
  const Volume volume = read_nrrd(dir / "v.nhdr");
  EXPECT_EQ(volume.value_at(0, 0, 0), 0);
  EXPECT_EQ(volume.value_at(1, 1, 1), 7);
  EXPECT_DOUBLE_EQ(volume.spacing_mm().x, 0.5);
  EXPECT_DOUBLE_EQ(volume.spacing_mm().z, 2);
  EXPECT_EQ(volume.direction(), Mat3::identity());
}

TEST(NrrdRead, DetachedGzipSkipsDecompressedBytes) {
  const auto dir = test::temp_dir();
  write_file(dir / "v.raw.gz", gzip("JUNK" + counting_bytes(8, 10)));
  write_file(dir / "v.nhdr",
             "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: gz\nbyte skip: 4\ndata file: v.raw.gz\n");
  const Volume volume = read_nrrd(dir / "v.nhdr");
  EXPECT_EQ(volume.value_min(), 10);
  EXPECT_EQ(volume.value_max(), 17);
}

TEST(NrrdRead, ByteSkipMinusOneTakesTheLastBytes) {
  const auto dir = test::temp_dir();
  write_file(dir / "v.raw", "some unknown header" + counting_bytes(8, 100));
  write_file(dir / "v.nhdr", "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\nbyte skip: -1\ndata file: v.raw\n");
  EXPECT_EQ(read_nrrd(dir / "v.nhdr").value_min(), 100);
}

TEST(NrrdRead, MultiFileFormatMinMaxStep) {
  const auto dir = test::temp_dir();
  for (int k = 0; k < 3; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "slices/s.%03d", k + 5);
    write_file(dir / name, little_endian_bytes(static_cast<std::int16_t>(-100 * k)) +
                               little_endian_bytes(static_cast<std::int16_t>(100 * k + 1)));
  }
  write_file(dir / "v.nhdr",
             "NRRD0004\ntype: short\ndimension: 3\nsizes: 2 1 3\nendian: little\nencoding: raw\n"
             "data file: slices/s.%03d 5 7 1\n");
  const Volume volume = read_nrrd(dir / "v.nhdr");
  EXPECT_EQ(volume.value_at(0, 0, 0), 0);
  EXPECT_EQ(volume.value_at(1, 0, 0), 1);
  EXPECT_EQ(volume.value_at(0, 0, 2), -200);
  EXPECT_EQ(volume.value_at(1, 0, 2), 201);
}

TEST(NrrdRead, MultiFileNegativeStepReadsInListedOrder) {
  const auto dir = test::temp_dir();
  for (int k = 1; k <= 3; ++k) write_file(dir / ("q." + std::to_string(k)), std::string(4, static_cast<char>(k)));
  write_file(dir / "v.nhdr", "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 3\nencoding: raw\ndata file: q.%d 3 1 -1\n");
  const Volume volume = read_nrrd(dir / "v.nhdr");
  EXPECT_EQ(volume.value_at(0, 0, 0), 3);
  EXPECT_EQ(volume.value_at(0, 0, 2), 1);
}

TEST(NrrdRead, MultiFileListWithSubdim) {
  const auto dir = test::temp_dir();
  write_file(dir / "a.raw", counting_bytes(4, 0));
  write_file(dir / "b.raw", counting_bytes(4, 4));
  // subdim 3 would be one file; subdim 2 is one slice per file, the default.
  write_file(dir / "v.nhdr",
             "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\ndata file: LIST 2\na.raw\n\nb.raw\n");
  const Volume volume = read_nrrd(dir / "v.nhdr");
  EXPECT_EQ(volume.value_at(0, 0, 1), 4);
  EXPECT_EQ(volume.value_at(1, 1, 1), 7);
}

TEST(NrrdRead, MultiFileSubdimOneIsOneRowPerFile) {
  const auto dir = test::temp_dir();
  for (int n = 0; n < 4; ++n) write_file(dir / ("r" + std::to_string(n)), counting_bytes(2, static_cast<std::size_t>(2 * n)));
  write_file(dir / "v.nhdr", "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\ndata file: r%d 0 3 1 1\n");
  const Volume volume = read_nrrd(dir / "v.nhdr");
  EXPECT_EQ(volume.value_at(1, 1, 1), 7);
}

TEST(NrrdRead, RasSpaceFlipsXAndYIntoLps) {
  const auto dir = test::temp_dir();
  write_file(dir / "v.nrrd",
             "NRRD0004\r\ntype: uint8\r\ndimension: 3\r\nspace: right-anterior-superior\r\nsizes: 2 2 2\r\n"
             "space directions: (2,0,0) (0, 3, 0) (0,0,4)\r\nspace origin: (10,20,30)\r\nencoding: raw\r\n\r\n" +
                 counting_bytes(8));
  const Volume volume = read_nrrd(dir / "v.nrrd");
  EXPECT_DOUBLE_EQ(volume.spacing_mm().x, 2);
  EXPECT_DOUBLE_EQ(volume.spacing_mm().y, 3);
  EXPECT_DOUBLE_EQ(volume.spacing_mm().z, 4);
  EXPECT_EQ(volume.direction(), Mat3::from_columns({-1, 0, 0}, {0, -1, 0}, {0, 0, 1}));
  EXPECT_DOUBLE_EQ(volume.origin_mm().x, -10);
  EXPECT_DOUBLE_EQ(volume.origin_mm().y, -20);
  EXPECT_DOUBLE_EQ(volume.origin_mm().z, 30);
  EXPECT_EQ(volume.value_at(1, 1, 1), 7);
}

TEST(NrrdRead, LpsRotatedDirectionsAreNormalised) {
  const auto dir = test::temp_dir();
  write_file(dir / "v.nrrd",
             "NRRD0004\ntype: uint8\ndimension: 3\nspace: LPS\nsizes: 1 1 1\n"
             "space directions: (0.6,0.8,0) (-1.6,1.2,0) (0,0,-5)\nencoding: raw\n\n" + counting_bytes(1));
  const Volume volume = read_nrrd(dir / "v.nrrd");
  EXPECT_NEAR(volume.spacing_mm().x, 1, 1e-12);
  EXPECT_NEAR(volume.spacing_mm().y, 2, 1e-12);
  EXPECT_NEAR(volume.spacing_mm().z, 5, 1e-12);
  EXPECT_NEAR(volume.direction().m[1][0], 0.8, 1e-12);
  EXPECT_NEAR(volume.direction().m[0][1], -0.8, 1e-12);
  EXPECT_NEAR(volume.direction().m[2][2], -1, 1e-12);
}

// ---- bad input: one test per case, each checking the message ----

const std::string kGoodFields = "type: uint8\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n";

Error nrrd_error(const std::string& header_text, const std::string& data = counting_bytes(8)) {
  const auto dir = test::temp_dir();
  write_file(dir / "bad.nrrd", header_text + "\n" + data);
  return error_from([&] { read_nrrd(dir / "bad.nrrd"); });
}

TEST(NrrdBadInput, WrongMagic) {
  const Error e = nrrd_error("NRRD0009\n" + kGoodFields);
  EXPECT_EQ(e.kind(), ErrorKind::format);
  EXPECT_THAT(e.what(), HasSubstr("bad.nrrd: magic is 'NRRD0009', expected NRRD0001 to NRRD0005"));
}

TEST(NrrdBadInput, EmptyFile) {
  const auto dir = test::temp_dir();
  write_file(dir / "e.nrrd", "");
  EXPECT_THAT(error_from([&] { read_nrrd(dir / "e.nrrd"); }).what(), HasSubstr("e.nrrd: file is empty"));
}

TEST(NrrdBadInput, BinaryGarbageInHeader) {
  const Error e = nrrd_error(std::string("NRRD0004\ntype: uint8\n\x01\x00\x02", 24));
  EXPECT_EQ(e.kind(), ErrorKind::format);
  EXPECT_THAT(e.what(), HasSubstr("header line 3 holds binary data"));
}

TEST(NrrdBadInput, LineWithoutColon) {
  const Error e = nrrd_error("NRRD0004\n" + kGoodFields + "this is not a field\n");
  EXPECT_THAT(e.what(), HasSubstr("header line 6 'this is not a field' is not 'field: value'"));
}

TEST(NrrdBadInput, DuplicateField) {
  const Error e = nrrd_error("NRRD0004\n" + kGoodFields + "sizes: 2 2 2\n");
  EXPECT_THAT(e.what(), HasSubstr("field 'sizes' appears twice"));
}

TEST(NrrdBadInput, DimensionNotThree) {
  const Error e = nrrd_error("NRRD0004\ntype: uint8\ndimension: 4\nsizes: 2 2 2 1\nencoding: raw\n");
  EXPECT_EQ(e.kind(), ErrorKind::unsupported);
  EXPECT_THAT(e.what(), HasSubstr("'dimension' is '4', expected 3"));
}

TEST(NrrdBadInput, MissingSizes) {
  const Error e = nrrd_error("NRRD0004\ntype: uint8\ndimension: 3\nencoding: raw\n");
  EXPECT_THAT(e.what(), HasSubstr("field 'sizes' is missing"));
}

TEST(NrrdBadInput, SizesWithTwoValues) {
  const Error e = nrrd_error("NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2\nencoding: raw\n");
  EXPECT_EQ(e.kind(), ErrorKind::format);
  EXPECT_THAT(e.what(), HasSubstr("bad.nrrd: 'sizes' has 2 values, expected 3"));
}

TEST(NrrdBadInput, ZeroSize) {
  const Error e = nrrd_error("NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 0 2\nencoding: raw\n");
  EXPECT_EQ(e.kind(), ErrorKind::format);
  EXPECT_THAT(e.what(), HasSubstr("'sizes' value 0 on axis y, expected a positive integer"));
}

TEST(NrrdBadInput, NegativeSize) {
  const Error e = nrrd_error("NRRD0004\ntype: uint8\ndimension: 3\nsizes: -2 2 2\nencoding: raw\n");
  EXPECT_EQ(e.kind(), ErrorKind::format);
  EXPECT_THAT(e.what(), HasSubstr("'sizes' value -2 on axis x, expected a positive integer"));
}

TEST(NrrdBadInput, NonNumericSize) {
  const Error e = nrrd_error("NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 two 2\nencoding: raw\n");
  EXPECT_THAT(e.what(), HasSubstr("'sizes' value 'two' is not an integer"));
}

TEST(NrrdBadInput, OverflowingSize) {
  const Error e = nrrd_error("NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 99999999999999999999 2\nencoding: raw\n");
  EXPECT_EQ(e.kind(), ErrorKind::format);
  EXPECT_THAT(e.what(), HasSubstr("'sizes' value '99999999999999999999' overflows a 64-bit integer"));
}

TEST(NrrdBadInput, AbsurdSizeHitsTheMemoryGuard) {
  const Error e = nrrd_error("NRRD0004\ntype: float\ndimension: 3\nsizes: 100000 100000 100000\nendian: little\nencoding: raw\n");
  EXPECT_EQ(e.kind(), ErrorKind::memory);
  EXPECT_THAT(e.what(), HasSubstr("bad.nrrd: volume 100000 x 100000 x 100000 float32 needs"));
}

TEST(NrrdBadInput, SizeProductOverflows) {
  const Error e = nrrd_error("NRRD0004\ntype: uint8\ndimension: 3\nsizes: 4294967296 4294967296 2\nencoding: raw\n");
  EXPECT_EQ(e.kind(), ErrorKind::memory);
  EXPECT_THAT(e.what(), HasSubstr("byte size overflows"));
}

TEST(NrrdBadInput, UnknownType) {
  const Error e = nrrd_error("NRRD0004\ntype: quaternion\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n");
  EXPECT_EQ(e.kind(), ErrorKind::unsupported);
  EXPECT_THAT(e.what(), HasSubstr("'type' is 'quaternion', expected uint8, uint16, int16 or float32"));
}

TEST(NrrdBadInput, DoubleTypeIsUnsupported) {
  const Error e = nrrd_error("NRRD0004\ntype: double\ndimension: 3\nsizes: 2 2 2\nendian: little\nencoding: raw\n");
  EXPECT_EQ(e.kind(), ErrorKind::unsupported);
  EXPECT_THAT(e.what(), HasSubstr("'type' is 'double'"));
}

TEST(NrrdBadInput, MissingEncoding) {
  const Error e = nrrd_error("NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\n");
  EXPECT_THAT(e.what(), HasSubstr("field 'encoding' is missing, expected raw or gzip"));
}

TEST(NrrdBadInput, Bzip2EncodingIsUnsupported) {
  const Error e = nrrd_error("NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nencoding: bzip2\n");
  EXPECT_EQ(e.kind(), ErrorKind::unsupported);
  EXPECT_THAT(e.what(), HasSubstr("'encoding' is 'bzip2', expected raw or gzip"));
}

TEST(NrrdBadInput, MissingEndianForShorts) {
  const Error e = nrrd_error("NRRD0004\ntype: short\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n", std::string(16, 'a'));
  EXPECT_THAT(e.what(), HasSubstr("field 'endian' is missing, expected little or big for int16 voxels"));
}

TEST(NrrdBadInput, BadEndian) {
  const Error e = nrrd_error("NRRD0004\ntype: short\ndimension: 3\nsizes: 2 2 2\nendian: pdp\nencoding: raw\n");
  EXPECT_THAT(e.what(), HasSubstr("'endian' is 'pdp', expected little or big"));
}

TEST(NrrdBadInput, TruncatedAttachedData) {
  const Error e = nrrd_error("NRRD0004\n" + kGoodFields, counting_bytes(5));
  EXPECT_EQ(e.kind(), ErrorKind::format);
  EXPECT_THAT(e.what(), HasSubstr("bad.nrrd: voxel data is truncated: it holds 5 bytes, expected 8"));
}

TEST(NrrdBadInput, SizesDoNotMatchTheFile) {
  const Error e = nrrd_error("NRRD0004\n" + kGoodFields, counting_bytes(27));
  EXPECT_THAT(e.what(), HasSubstr("voxel data holds 27 bytes, expected 8 (sizes or type do not match the file)"));
}

TEST(NrrdBadInput, GzipGarbage) {
  const Error e = nrrd_error("NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nencoding: gzip\n", "not gzip data at all");
  EXPECT_EQ(e.kind(), ErrorKind::format);
  EXPECT_THAT(e.what(), HasSubstr("bad.nrrd: compressed data is corrupt (zlib: incorrect header check)"));
}

TEST(NrrdBadInput, GzipTruncated) {
  const std::string packed = gzip(counting_bytes(4000));
  const Error e = nrrd_error("NRRD0004\ntype: uint8\ndimension: 3\nsizes: 20 20 10\nencoding: gzip\n",
                             packed.substr(0, packed.size() / 2));
  EXPECT_EQ(e.kind(), ErrorKind::format);
  EXPECT_THAT(e.what(), HasSubstr("compressed data is truncated"));
}

TEST(NrrdBadInput, GzipHoldsMoreThanTheSizes) {
  const Error e = nrrd_error("NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nencoding: gzip\n", gzip(counting_bytes(9)));
  EXPECT_THAT(e.what(), HasSubstr("compressed data holds more than the expected 8 bytes"));
}

TEST(NrrdBadInput, MissingDetachedDataFile) {
  const auto dir = test::temp_dir();
  write_file(dir / "v.nhdr", "NRRD0004\n" + kGoodFields + "data file: nowhere.raw\n");
  const Error e = error_from([&] { read_nrrd(dir / "v.nhdr"); });
  EXPECT_EQ(e.kind(), ErrorKind::io);
  EXPECT_THAT(e.what(), HasSubstr("nowhere.raw: cannot open data file named by"));
  EXPECT_THAT(e.what(), HasSubstr("v.nhdr (No such file or directory)"));
}

TEST(NrrdBadInput, MissingSliceInSeries) {
  const auto dir = test::temp_dir();
  write_file(dir / "s.0", counting_bytes(4));
  write_file(dir / "v.nhdr", "NRRD0004\n" + kGoodFields + "data file: s.%d 0 1 1\n");
  const Error e = error_from([&] { read_nrrd(dir / "v.nhdr"); });
  EXPECT_EQ(e.kind(), ErrorKind::io);
  EXPECT_THAT(e.what(), HasSubstr("s.1: cannot open data file"));
}

TEST(NrrdBadInput, SeriesCountDoesNotMatchSizes) {
  const Error e = nrrd_error("NRRD0004\n" + kGoodFields + "data file: s.%d 0 2 1\n");
  EXPECT_THAT(e.what(), HasSubstr("'data file' names 3 files, expected 2 for sizes 2 2 2"));
}

TEST(NrrdBadInput, SeriesWithUnsupportedConversion) {
  const Error e = nrrd_error("NRRD0004\n" + kGoodFields + "data file: s.%s 0 1 1\n");
  EXPECT_THAT(e.what(), HasSubstr("'data file' pattern 's.%s' is not supported"));
}

TEST(NrrdBadInput, SeriesWithZeroStep) {
  const Error e = nrrd_error("NRRD0004\n" + kGoodFields + "data file: s.%d 0 1 0\n");
  EXPECT_THAT(e.what(), HasSubstr("'data file' range 0 1 step 0 is empty"));
}

TEST(NrrdBadInput, ZeroSpacing) {
  const Error e = nrrd_error("NRRD0004\n" + kGoodFields + "spacings: 1 0 1\n");
  EXPECT_EQ(e.kind(), ErrorKind::format);
  EXPECT_THAT(e.what(), HasSubstr("'spacings' value 0.000000 on axis y, expected a finite positive number"));
}

TEST(NrrdBadInput, NanSpacing) {
  const Error e = nrrd_error("NRRD0004\n" + kGoodFields + "spacings: 1 1 nan\n");
  EXPECT_THAT(e.what(), HasSubstr("'spacings' value 'nan' is not a finite number"));
}

TEST(NrrdBadInput, SpacingsAndSpaceDirectionsTogether) {
  const Error e = nrrd_error("NRRD0004\n" + kGoodFields + "spacings: 1 1 1\nspace directions: (1,0,0) (0,1,0) (0,0,1)\n");
  EXPECT_THAT(e.what(), HasSubstr("'spacings' and 'space directions' are both given"));
}

TEST(NrrdBadInput, SpaceDirectionWithTwoComponents) {
  const Error e = nrrd_error("NRRD0004\n" + kGoodFields + "space directions: (1,0) (0,1,0) (0,0,1)\n");
  EXPECT_THAT(e.what(), HasSubstr("'space directions' has 2 values, expected 3"));
}

TEST(NrrdBadInput, ZeroLengthSpaceDirection) {
  const Error e = nrrd_error("NRRD0004\n" + kGoodFields + "space directions: (1,0,0) (0,0,0) (0,0,1)\n");
  EXPECT_THAT(e.what(), HasSubstr("'space directions' vector for axis y has length 0.000000"));
}

TEST(NrrdBadInput, ShearedSpaceDirections) {
  const Error e = nrrd_error("NRRD0004\n" + kGoodFields + "space directions: (1,0,0) (1,1,0) (0,0,1)\n");
  EXPECT_EQ(e.kind(), ErrorKind::unsupported);
  EXPECT_THAT(e.what(), HasSubstr("'space directions' axes x and y are not orthogonal"));
}

TEST(NrrdBadInput, UnknownSpace) {
  const Error e = nrrd_error("NRRD0004\n" + kGoodFields + "space: upside-down\n");
  EXPECT_THAT(e.what(), HasSubstr("'space' is 'upside-down', expected e.g. left-posterior-superior"));
}

TEST(NrrdBadInput, NegativeLineSkip) {
  const Error e = nrrd_error("NRRD0004\n" + kGoodFields + "line skip: -1\n");
  EXPECT_THAT(e.what(), HasSubstr("'line skip' is -1, expected 0 or more"));
}

TEST(NrrdBadInput, NanFloatVoxel) {
  const Error e = nrrd_error("NRRD0004\ntype: float\ndimension: 3\nsizes: 1 1 2\nendian: little\nencoding: raw\n",
                             little_endian_bytes(1.0f) + little_endian_bytes(std::numeric_limits<float>::infinity()));
  EXPECT_EQ(e.kind(), ErrorKind::format);
  EXPECT_THAT(e.what(), HasSubstr("bad.nrrd: voxel 1 is NaN or infinite"));
}

TEST(NrrdBadInput, UnreadablePathIsIoError) {
  const auto dir = test::temp_dir();
  const Error e = error_from([&] { read_nrrd(dir / "missing.nrrd"); });
  EXPECT_EQ(e.kind(), ErrorKind::io);
  EXPECT_THAT(e.what(), HasSubstr("missing.nrrd: cannot open the NRRD file (No such file or directory)"));
}

TEST(NrrdWrite, FailedWriteLeavesNoFile) {
  const auto dir = test::temp_dir();
  const Error e = error_from([&] { write_nrrd(dir / "no_such_folder" / "v.nrrd", Volume({1, 1, 1}, ScalarType::uint8)); });
  EXPECT_EQ(e.kind(), ErrorKind::io);
  EXPECT_THAT(e.what(), HasSubstr("cannot open for writing"));
  EXPECT_FALSE(std::filesystem::exists(dir / "no_such_folder"));
}

}  // namespace
}  // namespace dasray
