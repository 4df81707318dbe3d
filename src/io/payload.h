#pragma once
// Reading the voxel bytes a header describes: raw or compressed, attached or in one or more
// detached files, with the line/byte skips of NRRD and MetaImage. Shared by all readers.
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "dasray/io.h"
#include "dasray/volume.h"

namespace dasray::io {

enum class Encoding { raw, compressed };  // compressed: zlib or gzip, told apart by the stream

struct Payload {
  std::filesystem::path header;               // named in every message
  std::vector<std::filesystem::path> files;   // read in order, each holding an equal share
  std::uint64_t first_file_offset = 0;        // bytes before the data in files[0] (attached header)
  std::int64_t line_skip = 0;                 // text lines to skip at the start of each file
  std::int64_t byte_skip = 0;                 // then bytes to skip; -1: the data ends at end of file
  bool byte_skip_decompressed = false;        // NRRD skips decompressed bytes in compressed files
  Encoding encoding = Encoding::raw;
  std::optional<std::uint64_t> compressed_bytes;  // MetaImage CompressedDataSize (one file only)
  Endian endian = Endian::little;
};

// What the header says about the grid the payload fills.
struct GridInfo {
  Dims dims;
  ScalarType type = ScalarType::uint8;
  Vec3 spacing_mm{1, 1, 1};
  Vec3 origin_mm{0, 0, 0};
  Mat3 direction{};
};

// Opens `path` for binary reading; throws io "<path>: cannot open <what> (<reason>)".
std::ifstream open_binary(const std::filesystem::path& path, const std::string& what);

// Builds the volume: memory guard, then (for raw data) every file's size is checked before the
// voxels are allocated, then the data is read, converted to host byte order and its value range
// computed. Throws io for a missing or unreadable data file, format for truncated, over-long or
// corrupt data and NaN voxels, memory for sizes this machine cannot hold; all name the file.
Volume load_payload(const Payload& payload, const GridInfo& grid);

// A header's payload and grid, read without loading the voxels (read_nrrd and
// read_metaimage are load_payload of these; read_volume_box reads parts of them).
struct Described {
  Payload payload;
  GridInfo grid;
};
Described describe_nrrd(const std::filesystem::path& path);
Described describe_metaimage(const std::filesystem::path& path);

}  // namespace dasray::io
