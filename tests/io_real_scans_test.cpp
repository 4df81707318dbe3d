// The real scans in ../shared/data: every NRRD/MetaImage header there loads with the dims, type,
// spacing and value range its MANIFEST.md states. Skips (visibly) when the data is absent.
#include <gtest/gtest.h>

#include <cstring>

#include "dasray/io.h"
#include "test_support.h"

namespace dasray {
namespace {

struct Expected {
  Dims dims;
  ScalarType type;
  Vec3 spacing_mm;
  double value_min, value_max;
};

void expect_matches(const Volume& volume, const Expected& expected) {
  EXPECT_EQ(volume.dims(), expected.dims);
  EXPECT_EQ(volume.type(), expected.type) << scalar_name(volume.type());
  for (int axis = 0; axis < 3; ++axis)
    EXPECT_NEAR(volume.spacing_mm()[axis], expected.spacing_mm[axis], 1e-9) << "axis " << axis;
  EXPECT_EQ(volume.value_min(), expected.value_min);
  EXPECT_EQ(volume.value_max(), expected.value_max);
}

double mean_value(const Volume& volume) {
  return visit_scalar(volume.type(), [&](auto tag) {
    using T = decltype(tag);
    double sum = 0;
    const auto n = static_cast<std::size_t>(volume.dims().voxel_count());
    for (std::size_t i = 0; i < n; ++i) sum += static_cast<double>(volume.data<T>()[i]);
    return sum / static_cast<double>(n);
  });
}

bool same_voxels(const Volume& a, const Volume& b) {
  return a.bytes().size() == b.bytes().size() && std::memcmp(a.bytes().data(), b.bytes().data(), a.bytes().size()) == 0;
}

#define REQUIRE_FILE(path) \
  if (!std::filesystem::exists(path)) GTEST_SKIP() << (path) << " not found: skipping"

TEST(RealScans, InvesaliusHeadCtNhdrAndMhdAgree) {
  DASRAY_REQUIRE_SHARED_DATA(data);
  const auto dir = data / "ct_head_invesalius_0051";
  REQUIRE_FILE(dir / "ct0051.nhdr");
  const Expected expected{{256, 256, 108}, ScalarType::int16, {0.9570312, 0.9570312, 1.5}, -1024, 2986};
  const Volume nrrd = read_volume(dir / "ct0051.nhdr");
  expect_matches(nrrd, expected);
  EXPECT_NEAR(mean_value(nrrd), -586, 1.0);  // MANIFEST: mean -586
  const Volume meta = read_volume(dir / "ct0051.mhd");
  expect_matches(meta, expected);
  EXPECT_TRUE(same_voxels(nrrd, meta));
}

TEST(RealScans, StanfordCtHeadBigEndianNhdrAndMhdAgree) {
  DASRAY_REQUIRE_SHARED_DATA(data);
  const auto dir = data / "ct_head_stanford_cthead";
  REQUIRE_FILE(dir / "cthead.nhdr");
  // Read little-endian, the maximum would be 65291 (MANIFEST); big-endian gives 0..3272.
  const Expected expected{{256, 256, 113}, ScalarType::uint16, {1, 1, 2}, 0, 3272};
  const Volume nrrd = read_volume(dir / "cthead.nhdr");
  expect_matches(nrrd, expected);
  const Volume meta = read_volume(dir / "cthead.mhd");
  expect_matches(meta, expected);
  EXPECT_TRUE(same_voxels(nrrd, meta));
}

TEST(RealScans, VtkHeadsqOriginalQuarterNhdr) {
  DASRAY_REQUIRE_SHARED_DATA(data);
  const auto path = data / "ct_head_vtk_headsq" / "slices" / "quarter.nhdr";
  REQUIRE_FILE(path);
  expect_matches(read_volume(path), {{64, 64, 93}, ScalarType::int16, {3.2, 3.2, 1.5}, 0, 3926});
}

TEST(RealScans, LidcChestZlibMhaWithOrientation) {
  DASRAY_REQUIRE_SHARED_DATA(data);
  const auto path = data / "ct_chest_lidc2" / "LIDC2.mha";
  REQUIRE_FILE(path);
  const Volume volume = read_volume(path);
  expect_matches(volume, {{256, 256, 133}, ScalarType::uint8, {1.40625, 1.40625, 2.5}, 0, 255});
  EXPECT_NEAR(volume.origin_mm().x, 0, 1e-9);
  EXPECT_NEAR(volume.origin_mm().y, 360, 1e-9);
  EXPECT_NEAR(volume.origin_mm().z, 332.5, 1e-9);
  const Mat3 flip_yz = Mat3::from_columns({1, 0, 0}, {0, -1, 0}, {0, 0, -1});
  for (int row = 0; row < 3; ++row)
    for (int col = 0; col < 3; ++col) EXPECT_NEAR(volume.direction().m[row][col], flip_yz.m[row][col], 1e-12);
}

TEST(RealScans, ToothAttachedNrrdWithSpaceDirections) {
  DASRAY_REQUIRE_SHARED_DATA(data);
  const auto path = data / "ct_tooth" / "tooth.nrrd";
  REQUIRE_FILE(path);
  const Volume volume = read_volume(path);
  expect_matches(volume, {{103, 94, 161}, ScalarType::uint8, {1, 1, 1}, 0, 255});
  EXPECT_EQ(volume.direction(), Mat3::identity());
}

TEST(RealScans, HeadMrVolumeMinimalMhd) {
  DASRAY_REQUIRE_SHARED_DATA(data);
  const auto path = data / "mri_head_vtk_headmrvolume" / "HeadMRVolume.mhd";
  REQUIRE_FILE(path);
  expect_matches(read_volume(path), {{48, 62, 42}, ScalarType::uint8, {4, 4, 4}, 0, 255});
}

TEST(RealScans, SciVisDerivedGzipNrrds) {
  DASRAY_REQUIRE_SHARED_DATA(data);
  const struct {
    const char* header;
    Dims dims;
  } scans[] = {{"scivis_aneurism/derived/aneurism.nhdr", {256, 256, 256}},
               {"scivis_bonsai/derived/bonsai.nhdr", {256, 256, 256}},
               {"scivis_engine/derived/engine.nhdr", {256, 256, 128}},
               {"scivis_neghip/derived/neghip.nhdr", {66, 66, 66}}};
  int loaded = 0;
  for (const auto& scan : scans) {
    if (!std::filesystem::exists(data / scan.header)) continue;
    SCOPED_TRACE(scan.header);
    expect_matches(read_volume(data / scan.header), {scan.dims, ScalarType::uint8, {1, 1, 1}, 0, 255});
    ++loaded;
  }
  if (loaded == 0) GTEST_SKIP() << "no scivis_*/derived/*.nhdr found: skipping";
}

}  // namespace
}  // namespace dasray
