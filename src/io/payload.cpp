#include "io/payload.h"

#include <cerrno>
#include <cstring>
#include <span>

#include "io/byte_order.h"
#include "io/header_text.h"
#include "io/zlib_inflate.h"

namespace dasray::io {

namespace {

// Where one file's voxels start and how many bytes follow.
struct Located {
  std::uint64_t pos = 0;
  std::uint64_t available = 0;
  std::uint64_t skip_decompressed = 0;
};

// How one file of the payload is named in messages.
std::string describe(const Payload& payload, const std::filesystem::path& file) {
  return file == payload.header ? std::string("voxel data") : "data file '" + file.string() + "'";
}

std::ifstream open_part(const Payload& payload, const std::filesystem::path& file) {
  return open_binary(file, file == payload.header ? std::string("the file")
                                                   : "data file named by " + payload.header.string());
}

[[noreturn]] void fail_truncated(const Payload& payload, const std::filesystem::path& file, std::uint64_t available,
                                 std::uint64_t expected) {
  fail(ErrorKind::format, payload.header,
       describe(payload, file) + " is truncated: it holds " + std::to_string(available) + " bytes, expected " +
           std::to_string(expected));
}

// Skips `lines` text lines from `pos`; returns the offset just past the last newline.
std::uint64_t skip_lines(std::ifstream& in, std::uint64_t pos, const Payload& payload, const std::filesystem::path& file) {
  std::streambuf* buffer = in.rdbuf();
  for (std::int64_t n = 0; n < payload.line_skip; ++n) {
    int c = 0;
    while ((c = buffer->sbumpc()) != std::char_traits<char>::eof() && c != '\n') ++pos;
    if (c == std::char_traits<char>::eof())
      fail(ErrorKind::format, payload.header,
           "'line skip' " + std::to_string(payload.line_skip) + " passes the end of " + describe(payload, file));
    ++pos;
  }
  return pos;
}

// Applies the attached-header offset, line skip and byte skip to file `index` (open as `in`)
// and checks that a raw file holds exactly `expected` bytes of voxels.
Located locate(const Payload& payload, std::size_t index, std::ifstream& in, std::uint64_t expected) {
  const std::filesystem::path& file = payload.files[index];
  std::error_code ec;
  const std::uint64_t size = std::filesystem::file_size(file, ec);
  if (ec) fail(ErrorKind::io, file, "cannot read the file size (" + ec.message() + ")");
  const bool compressed = payload.encoding == Encoding::compressed;

  Located at;
  at.pos = index == 0 ? payload.first_file_offset : 0;
  if (at.pos > size) fail_truncated(payload, file, 0, expected);
  in.seekg(static_cast<std::streamoff>(at.pos));
  at.pos = skip_lines(in, at.pos, payload, file);
  if (payload.byte_skip == -1) {
    if (compressed) fail(ErrorKind::format, payload.header, "'byte skip' -1 needs raw encoding, expected 0 or more");
    if (size - at.pos < expected) fail_truncated(payload, file, size - at.pos, expected);
    at.pos = size - expected;
  } else if (compressed && payload.byte_skip_decompressed) {
    at.skip_decompressed = static_cast<std::uint64_t>(payload.byte_skip);
  } else {
    at.pos += static_cast<std::uint64_t>(payload.byte_skip);
    if (at.pos > size) fail_truncated(payload, file, 0, expected);
  }
  at.available = size - at.pos;

  if (compressed) {
    if (payload.compressed_bytes && *payload.compressed_bytes > at.available)
      fail(ErrorKind::format, payload.header,
           "'CompressedDataSize' is " + std::to_string(*payload.compressed_bytes) + " but " + describe(payload, file) +
               " has only " + std::to_string(at.available) + " bytes: truncated");
  } else if (at.available < expected) {
    fail_truncated(payload, file, at.available, expected);
  } else if (at.available > expected) {
    fail(ErrorKind::format, payload.header,
         describe(payload, file) + " holds " + std::to_string(at.available) + " bytes, expected " +
             std::to_string(expected) + " (sizes or type do not match the file)");
  }
  return at;
}

void read_part(const Payload& payload, std::size_t index, std::span<std::byte> out) {
  const std::filesystem::path& file = payload.files[index];
  std::ifstream in = open_part(payload, file);
  const Located at = locate(payload, index, in, out.size());
  in.seekg(static_cast<std::streamoff>(at.pos));
  if (!in) fail(ErrorKind::io, file, "cannot seek to byte " + std::to_string(at.pos));
  if (payload.encoding == Encoding::compressed) {
    inflate_exactly(in, payload.compressed_bytes.value_or(at.available), at.skip_decompressed, out, file);
    return;
  }
  in.read(reinterpret_cast<char*>(out.data()), static_cast<std::streamsize>(out.size()));
  if (static_cast<std::size_t>(in.gcount()) != out.size())
    fail_truncated(payload, file, static_cast<std::uint64_t>(in.gcount()), out.size());
}

}  // namespace

std::ifstream open_binary(const std::filesystem::path& path, const std::string& what) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) fail(ErrorKind::io, path, "cannot open " + what + ": it is a folder");
  errno = 0;
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(ErrorKind::io, path, "cannot open " + what + " (" + std::strerror(errno ? errno : ENOENT) + ")");
  return in;
}

Volume load_payload(const Payload& payload, const GridInfo& grid) {
  const std::size_t total = with_file_context(payload.header, [&] { return checked_volume_bytes(grid.dims, grid.type); });
  const std::size_t count = payload.files.size();
  if (count == 0 || total % count != 0)
    fail(ErrorKind::format, payload.header,
         "voxel data is split over " + std::to_string(count) + " files, expected a count that divides the volume");
  const std::size_t per_file = total / count;

  // Check every file before allocating, so a wrong header fails without touching memory.
  for (std::size_t i = 0; i < count; ++i) {
    std::ifstream in = open_part(payload, payload.files[i]);
    locate(payload, i, in, per_file);
  }
  Volume volume = with_file_context(payload.header, [&] {
    return Volume(grid.dims, grid.type, grid.spacing_mm, grid.origin_mm);
  });
  volume.set_direction(grid.direction);
  const std::span<std::byte> bytes = volume.bytes();
  for (std::size_t i = 0; i < count; ++i) read_part(payload, i, bytes.subspan(i * per_file, per_file));
  to_host_order(bytes, scalar_size(grid.type), payload.endian);
  with_file_context(payload.header, [&] { volume.update_range(); });
  return volume;
}

}  // namespace dasray::io
