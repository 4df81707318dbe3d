#include "io/zlib_deflate.h"

#include <algorithm>
#include <string>

#include "dasray/error.h"

namespace dasray::io {

Deflater::Deflater(std::ostream& out, bool gzip) : out_(out) {
  // 15 + 16 asks zlib for a gzip wrapper instead of the zlib one.
  if (deflateInit2(&stream_, Z_DEFAULT_COMPRESSION, Z_DEFLATED, gzip ? 15 + 16 : 15, 8, Z_DEFAULT_STRATEGY) != Z_OK)
    throw Error(ErrorKind::memory, "cannot start zlib deflate");
}

Deflater::~Deflater() { deflateEnd(&stream_); }

void Deflater::write(std::span<const std::byte> data) {
  constexpr std::size_t kMaxChunk = 1 << 30;  // z_stream counts in 32-bit uInt
  while (!data.empty()) {
    const std::size_t n = std::min(data.size(), kMaxChunk);
    stream_.next_in = reinterpret_cast<Bytef*>(const_cast<std::byte*>(data.data()));
    stream_.avail_in = static_cast<uInt>(n);
    pump(Z_NO_FLUSH);
    data = data.subspan(n);
  }
}

void Deflater::finish() {
  stream_.next_in = nullptr;
  stream_.avail_in = 0;
  pump(Z_FINISH);
}

void Deflater::pump(int flush) {
  unsigned char buffer[64 << 10];
  int status = Z_OK;
  do {
    stream_.next_out = buffer;
    stream_.avail_out = sizeof buffer;
    status = deflate(&stream_, flush);
    if (status == Z_STREAM_ERROR) throw Error(ErrorKind::io, "zlib deflate failed");
    out_.write(reinterpret_cast<const char*>(buffer), static_cast<std::streamsize>(sizeof buffer - stream_.avail_out));
    if (!out_) throw Error(ErrorKind::io, "write failed (disk full?)");
  } while (stream_.avail_out == 0 || (flush == Z_FINISH && status != Z_STREAM_END));
}

}  // namespace dasray::io
