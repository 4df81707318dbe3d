// read_volume: dispatch by extension, raw via layout or sidecar, and its error kinds.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include "dasray/io.h"
#include "io_test_support.h"
#include "test_support.h"

namespace dasray {
namespace {

using ::testing::HasSubstr;
using namespace test;

const std::string kEightVoxels = "\x05\x01\x02\x03\x04\x09\x06\x07";

TEST(ReadVolume, DispatchesNrrdAndNhdrByExtension) {
  const auto dir = test::temp_dir();
  const std::string nrrd = "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n\n" + kEightVoxels;
  write_file(dir / "a.nrrd", nrrd);
  write_file(dir / "b.NHDR", nrrd);
  for (const char* name : {"a.nrrd", "b.NHDR"}) {
    const Volume volume = read_volume(dir / name);
    EXPECT_EQ(volume.dims(), (Dims{2, 2, 2})) << name;
    EXPECT_EQ(volume.value_min(), 1) << name;
    EXPECT_EQ(volume.value_max(), 9) << name;
  }
}

TEST(ReadVolume, DispatchesMhaAndMhdByExtension) {
  const auto dir = test::temp_dir();
  const std::string header = "NDims = 3\nDimSize = 2 2 2\nElementType = MET_UCHAR\nElementDataFile = ";
  write_file(dir / "a.mha", header + "LOCAL\n" + kEightVoxels);
  write_file(dir / "b.raw", kEightVoxels);
  write_file(dir / "b.mhd", header + "b.raw\n");
  EXPECT_EQ(read_volume(dir / "a.mha").value_max(), 9);
  EXPECT_EQ(read_volume(dir / "b.mhd").value_max(), 9);
}

TEST(ReadVolume, RawWithExplicitLayout) {
  const auto dir = test::temp_dir();
  write_file(dir / "v.dat", kEightVoxels);
  RawLayout layout;
  layout.dims = {2, 2, 2};
  const Volume volume = read_volume(dir / "v.dat", layout);
  EXPECT_EQ(volume.value_min(), 1);
  EXPECT_EQ(volume.value_max(), 9);
}

TEST(ReadVolume, RawWithSidecar) {
  const auto dir = test::temp_dir();
  write_file(dir / "v.raw", kEightVoxels);
  write_file(dir / "v.raw.json", R"({"dims":[2,4,1],"type":"uint8","spacing":[1,1,2.5]})");
  const Volume volume = read_volume(dir / "v.raw");
  EXPECT_EQ(volume.dims(), (Dims{2, 4, 1}));
  EXPECT_DOUBLE_EQ(volume.spacing_mm().z, 2.5);
  EXPECT_EQ(volume.value_max(), 9);
}

TEST(ReadVolume, UnknownExtensionWithoutLayoutIsUnsupported) {
  const auto dir = test::temp_dir();
  write_file(dir / "v.xyz", kEightVoxels);
  const Error e = error_from([&] { read_volume(dir / "v.xyz"); });
  EXPECT_EQ(e.kind(), ErrorKind::unsupported);
  EXPECT_THAT(e.what(), HasSubstr("v.xyz: unknown volume format '.xyz', expected a DICOM folder or file, .nii, .nii.gz, .hdr, .inv3, .nrrd, .nhdr, .mhd, .mha"));
  EXPECT_THAT(e.what(), HasSubstr("'v.xyz.json' sidecar"));
}

TEST(ReadVolume, MissingFileIsIoError) {
  const auto dir = test::temp_dir();
  for (const char* name : {"none.raw", "none.nrrd", "none.mha"}) {
    const Error e = error_from([&] { read_volume(dir / name); });
    EXPECT_EQ(e.kind(), ErrorKind::io) << name;
    EXPECT_THAT(e.what(), HasSubstr(std::string(name) + ": cannot open"));
  }
}

TEST(ReadVolume, BadSidecarNamesTheSidecar) {
  const auto dir = test::temp_dir();
  write_file(dir / "v.raw", kEightVoxels);
  write_file(dir / "v.raw.json", R"({"dims":[2,2],"type":"uint8"})");
  const Error e = error_from([&] { read_volume(dir / "v.raw"); });
  EXPECT_EQ(e.kind(), ErrorKind::format);
  EXPECT_THAT(e.what(), HasSubstr("v.raw.json: 'dims'"));
}

}  // namespace
}  // namespace dasray
