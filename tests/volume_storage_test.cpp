// Volume's voxel storage (VoxelStorage): zeroed without writing the zeros, on both of its
// paths (fresh mappings from 4 MiB up, calloc below), and copies that own their voxels.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstddef>
#include <memory>
#include <utility>
#include <vector>

#include "dasray/volume.h"

namespace dasray {
namespace {

bool all_zero(const Volume& v) {
  const auto bytes = v.bytes();
  return std::all_of(bytes.begin(), bytes.end(), [](std::byte b) { return b == std::byte{0}; });
}

TEST(VoxelStorage, NewVolumesAreZeroOnBothPaths) {
  const Volume small({7, 5, 3}, ScalarType::int16);             // 210 bytes: calloc
  const Volume large({128, 128, 130}, ScalarType::int16);       // 4.06 MiB: a fresh mapping
  EXPECT_EQ(small.bytes().size(), 7u * 5 * 3 * 2);
  EXPECT_EQ(large.bytes().size(), 128u * 128 * 130 * 2);
  EXPECT_TRUE(all_zero(small));
  EXPECT_TRUE(all_zero(large));
}

TEST(VoxelStorage, CopiesOwnTheirVoxelsAndMovesLeaveTheSourceEmpty) {
  for (Dims dims : {Dims{9, 4, 2}, Dims{160, 160, 90}}) {
    Volume a(dims, ScalarType::uint16);
    a.set_value(1, 2, 1, 1234);
    a.set_value(dims.x - 1, dims.y - 1, dims.z - 1, 77);
    Volume b(a);
    EXPECT_NE(b.bytes().data(), a.bytes().data());
    EXPECT_TRUE(std::equal(a.bytes().begin(), a.bytes().end(), b.bytes().begin(), b.bytes().end()));
    b.set_value(1, 2, 1, 5);
    EXPECT_EQ(a.value_at(1, 2, 1), 1234) << "the copy shares the original's voxels";
    Volume c(std::move(b));
    EXPECT_EQ(c.value_at(1, 2, 1), 5);
    EXPECT_EQ(c.value_at(dims.x - 1, dims.y - 1, dims.z - 1), 77);
    EXPECT_TRUE(b.bytes().empty());  // NOLINT(bugprone-use-after-move): moved-from is empty
    c = a;  // copy-assign over owned storage releases it
    EXPECT_EQ(c.value_at(1, 2, 1), 1234);
  }
}

TEST(VoxelStorage, CopyOfAWrappedVolumeOwnsItsVoxels) {
  auto memory = std::make_shared<std::vector<std::byte>>(4 * 3 * 2, std::byte{3});
  const Volume wrapped = Volume::wrap({4, 3, 2}, ScalarType::uint8, *memory, memory);
  const Volume copy(wrapped);
  EXPECT_TRUE(wrapped.wraps_external_memory());
  EXPECT_FALSE(copy.wraps_external_memory());
  (*memory)[0] = std::byte{9};
  EXPECT_EQ(copy.value_at(0, 0, 0), 3);
  EXPECT_EQ(copy.value_at(3, 2, 1), 3);
}

}  // namespace
}  // namespace dasray
