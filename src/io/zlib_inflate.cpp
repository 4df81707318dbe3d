#include "io/zlib_inflate.h"

#include <zlib.h>

#include <algorithm>
#include <string>
#include <vector>

#include "io/header_text.h"

namespace dasray::io {

namespace {

constexpr std::size_t kInputChunk = 256 << 10;
constexpr std::size_t kMaxOutputChunk = 1 << 30;  // z_stream counts in 32-bit uInt

// Owns the z_stream so every exit path, exceptions included, calls inflateEnd.
class Inflater {
 public:
  explicit Inflater(const std::filesystem::path& file) {
    // 15 + 32: maximum window, and accept either a zlib or a gzip header.
    if (inflateInit2(&stream_, 15 + 32) != Z_OK) fail(ErrorKind::memory, file, "cannot start zlib inflate");
  }
  ~Inflater() { inflateEnd(&stream_); }
  Inflater(const Inflater&) = delete;
  Inflater& operator=(const Inflater&) = delete;
  z_stream& operator*() { return stream_; }

 private:
  z_stream stream_{};
};

}  // namespace

void inflate_exactly(std::istream& in, std::uint64_t max_input_bytes, std::uint64_t skip_bytes,
                     std::span<std::byte> out, const std::filesystem::path& file) {
  Inflater inflater(file);
  z_stream& zs = *inflater;
  std::vector<unsigned char> input(kInputChunk);
  unsigned char scratch[16 << 10];
  std::uint64_t input_left = max_input_bytes, to_skip = skip_bytes;
  std::size_t filled = 0;
  const std::string expected = std::to_string(out.size()) + " bytes";
  auto truncated = [&] {
    if (filled == out.size())
      fail(ErrorKind::format, file, "compressed data is truncated: its end-of-stream marker is missing");
    fail(ErrorKind::format, file,
         "compressed data is truncated: it ends after " + std::to_string(filled) + " of " + expected);
  };

  while (true) {
    // Refill the input when zlib has used it all.
    if (zs.avail_in == 0 && input_left > 0) {
      in.read(reinterpret_cast<char*>(input.data()),
              static_cast<std::streamsize>(std::min<std::uint64_t>(input.size(), input_left)));
      const auto got = static_cast<std::size_t>(in.gcount());
      if (in.bad()) fail(ErrorKind::io, file, "read error in compressed data");
      input_left = got == 0 ? 0 : input_left - got;
      zs.next_in = input.data();
      zs.avail_in = static_cast<uInt>(got);
    }
    // Output goes to the discard buffer while skipping, then into `out`, then one probe byte to
    // detect a stream longer than the volume.
    const bool probing = to_skip == 0 && filled == out.size();
    if (to_skip > 0) {
      zs.next_out = scratch;
      zs.avail_out = static_cast<uInt>(std::min<std::uint64_t>(sizeof scratch, to_skip));
    } else if (!probing) {
      zs.next_out = reinterpret_cast<unsigned char*>(out.data()) + filled;
      zs.avail_out = static_cast<uInt>(std::min(out.size() - filled, kMaxOutputChunk));
    } else {
      zs.next_out = scratch;
      zs.avail_out = 1;
    }
    const uInt room = zs.avail_out;
    const int status = inflate(&zs, Z_NO_FLUSH);
    const std::size_t produced = room - zs.avail_out;
    if (probing && produced > 0)
      fail(ErrorKind::format, file, "compressed data holds more than the expected " + expected + " (check sizes and type)");
    if (to_skip > 0) to_skip -= produced;
    else filled += produced;

    if (status == Z_STREAM_END) {
      if (to_skip == 0 && filled == out.size()) return;
      // Concatenated gzip members are one valid stream; continue with the next member.
      if (zs.avail_in == 0 && input_left == 0) truncated();
      if (inflateReset(&zs) != Z_OK) fail(ErrorKind::format, file, "cannot restart zlib inflate");
      continue;
    }
    if (status == Z_BUF_ERROR || (status == Z_OK && produced == 0)) {
      if (zs.avail_in == 0 && input_left == 0) truncated();
      continue;
    }
    if (status != Z_OK)
      fail(ErrorKind::format, file,
           std::string("compressed data is corrupt (zlib: ") + (zs.msg ? zs.msg : "error " + std::to_string(status)) + ")");
  }
}

}  // namespace dasray::io
