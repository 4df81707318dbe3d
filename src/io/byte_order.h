#pragma once
// Byte order of files versus this machine, and swapping voxels in place between the two.
#include <bit>
#include <cstddef>
#include <cstdint>
#include <span>

#include "dasray/io.h"

namespace dasray::io {

constexpr Endian host_endian() { return std::endian::native == std::endian::big ? Endian::big : Endian::little; }

// Reverses the bytes of every `element_size`-byte element of `bytes` (sizes 1, 2 and 4).
inline void swap_bytes_in_place(std::span<std::byte> bytes, std::size_t element_size) {
  if (element_size == 2) {
    for (std::size_t i = 0; i + 1 < bytes.size(); i += 2) std::swap(bytes[i], bytes[i + 1]);
  } else if (element_size == 4) {
    for (std::size_t i = 0; i + 3 < bytes.size(); i += 4) {
      std::swap(bytes[i], bytes[i + 3]);
      std::swap(bytes[i + 1], bytes[i + 2]);
    }
  }
}

// Converts voxels stored in `file_endian` order to this machine's order (or back: it is symmetric).
inline void to_host_order(std::span<std::byte> bytes, std::size_t element_size, Endian file_endian) {
  if (file_endian != host_endian()) swap_bytes_in_place(bytes, element_size);
}

}  // namespace dasray::io
