#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <fstream>

#include "dasray/atomic_file.h"
#include "dasray/error.h"
#include "dasray/image.h"

namespace dasray {

static std::uint8_t to_byte(float v) {
  return static_cast<std::uint8_t>(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f));
}

Image8 to_rgb8(const ImageF& rgba, float background) {
  if (rgba.channels != 4) throw Error(ErrorKind::argument, "to_rgb8 expects a 4-channel premultiplied image");
  if (rgba.width < 0 || rgba.height < 0 || rgba.pixels.size() != std::size_t(rgba.width) * rgba.height * 4)
    throw Error(ErrorKind::argument, "to_rgb8: the pixel buffer does not match its size");
  Image8 out{rgba.width, rgba.height, 3, {}};
  out.pixels.resize(std::size_t(rgba.width) * rgba.height * 3);
  for (std::size_t p = 0; p < std::size_t(rgba.width) * rgba.height; ++p) {
    const float* src = &rgba.pixels[p * 4];
    const float behind = background * (1.0f - src[3]);  // premultiplied "over"
    for (int c = 0; c < 3; ++c) out.pixels[p * 3 + c] = to_byte(src[c] + behind);
  }
  return out;
}

static constexpr char kFloatMagic[8] = {'D', 'A', 'S', 'R', 'A', 'Y', 'F', '1'};

void write_float_image(const std::filesystem::path& path, const ImageF& image) {
  // Refuse here what read_float_image would refuse, so no unreadable dump is ever written.
  if (image.channels != 1 && image.channels != 3 && image.channels != 4)
    throw Error(ErrorKind::argument, path.string() + ": cannot write a float image with " +
                                         std::to_string(image.channels) + " channels, expected 1, 3 or 4");
  if (image.width <= 0 || image.height <= 0 || image.width > 65536 || image.height > 65536 ||
      image.pixels.size() != std::size_t(image.width) * image.height * image.channels)
    throw Error(ErrorKind::argument, path.string() + ": float image buffer does not match its size");
  write_file_atomically(path, [&](std::ostream& out) {
    const std::int32_t header[3] = {image.width, image.height, image.channels};
    out.write(kFloatMagic, sizeof kFloatMagic);
    out.write(reinterpret_cast<const char*>(header), sizeof header);
    out.write(reinterpret_cast<const char*>(image.pixels.data()),
              static_cast<std::streamsize>(image.pixels.size() * sizeof(float)));
  });
}

ImageF read_float_image(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(ErrorKind::io, path.string() + ": cannot open for reading");
  char magic[8];
  std::int32_t header[3];
  in.read(magic, sizeof magic);
  in.read(reinterpret_cast<char*>(header), sizeof header);
  if (!in || std::memcmp(magic, kFloatMagic, sizeof magic) != 0)
    throw Error(ErrorKind::format, path.string() + ": not a dasray float image (bad magic)");
  if (header[0] <= 0 || header[1] <= 0 || header[0] > 65536 || header[1] > 65536 ||
      (header[2] != 1 && header[2] != 3 && header[2] != 4))
    throw Error(ErrorKind::format, path.string() + ": implausible float image header");
  // Check the size against the file before allocating: a header may claim 64 GiB.
  const std::uint64_t pixel_bytes = std::uint64_t(header[0]) * std::uint64_t(header[1]) * std::uint64_t(header[2]) * 4;
  std::error_code ec;
  const std::uint64_t file_bytes = std::filesystem::file_size(path, ec);
  const std::uint64_t header_bytes = sizeof magic + sizeof header;
  if (ec || file_bytes < header_bytes + pixel_bytes)
    throw Error(ErrorKind::format, path.string() + ": float image is truncated");
  if (file_bytes > header_bytes + pixel_bytes)
    throw Error(ErrorKind::format, path.string() + ": float image has " +
                                       std::to_string(file_bytes - header_bytes - pixel_bytes) +
                                       " byte(s) after the pixels");
  ImageF image{header[0], header[1], header[2], {}};
  image.pixels.resize(std::size_t(image.width) * image.height * image.channels);
  in.read(reinterpret_cast<char*>(image.pixels.data()), static_cast<std::streamsize>(pixel_bytes));
  if (in.gcount() != static_cast<std::streamsize>(pixel_bytes))
    throw Error(ErrorKind::format, path.string() + ": float image is truncated");
  return image;
}

}  // namespace dasray
