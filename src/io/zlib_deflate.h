#pragma once
// Streaming zlib/gzip compression into an output stream (the NRRD writer's "encoding: gzip").
#include <cstddef>
#include <ostream>
#include <span>

#include <zlib.h>

namespace dasray::io {

// Compresses everything passed to write() into `out`, as gzip (NRRD) or zlib (MetaImage).
// finish() must be called once at the end; errors throw dasray::Error(io).
class Deflater {
 public:
  Deflater(std::ostream& out, bool gzip);
  ~Deflater();
  Deflater(const Deflater&) = delete;
  Deflater& operator=(const Deflater&) = delete;

  void write(std::span<const std::byte> data);
  void finish();

 private:
  void pump(int flush);

  std::ostream& out_;
  z_stream stream_{};
};

}  // namespace dasray::io
