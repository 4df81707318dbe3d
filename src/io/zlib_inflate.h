#pragma once
// Streaming zlib/gzip decompression straight into a volume's voxel buffer.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <istream>
#include <span>

namespace dasray::io {

// Inflates a zlib or gzip stream (told apart by its header) read from `in`, reading at most
// `max_input_bytes`. Discards the first `skip_bytes` decompressed bytes, then fills `out`
// exactly. Throws format naming `file` for corrupt data, a stream that ends before `out` is
// full ("truncated"), or one that holds more than that.
void inflate_exactly(std::istream& in, std::uint64_t max_input_bytes, std::uint64_t skip_bytes,
                     std::span<std::byte> out, const std::filesystem::path& file);

}  // namespace dasray::io
