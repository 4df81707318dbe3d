#include <algorithm>
#include <cmath>
#include <cstring>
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
  ImageF image{header[0], header[1], header[2], {}};
  image.pixels.resize(std::size_t(image.width) * image.height * image.channels);
  in.read(reinterpret_cast<char*>(image.pixels.data()), static_cast<std::streamsize>(image.pixels.size() * 4));
  if (in.gcount() != static_cast<std::streamsize>(image.pixels.size() * 4))
    throw Error(ErrorKind::format, path.string() + ": float image is truncated");
  return image;
}

}  // namespace dasray
