// PNG files through libpng's simplified API (png_image), which handles every colour type.
#include <png.h>

#include <cstdint>
#include <cstring>
#include <string>
#include <fstream>

#include "dasray/atomic_file.h"
#include "dasray/error.h"
#include "dasray/image.h"

namespace dasray {

static png_uint_32 png_format_for(int channels, const std::filesystem::path& path) {
  switch (channels) {
    case 1: return PNG_FORMAT_GRAY;
    case 3: return PNG_FORMAT_RGB;
    case 4: return PNG_FORMAT_RGBA;
  }
  throw Error(ErrorKind::argument, path.string() + ": cannot write a PNG with " + std::to_string(channels) +
                                       " channels, expected 1, 3 or 4");
}

void write_png(const std::filesystem::path& path, const Image8& image) {
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  png.width = static_cast<png_uint_32>(image.width);
  png.height = static_cast<png_uint_32>(image.height);
  png.format = png_format_for(image.channels, path);
  if (image.width <= 0 || image.height <= 0 ||
      image.pixels.size() != std::size_t(image.width) * image.height * image.channels)
    throw Error(ErrorKind::argument, path.string() + ": image buffer does not match its size");

  // Encode to memory first: the file is only touched once the whole PNG exists.
  png_alloc_size_t size = 0;
  if (!png_image_write_to_memory(&png, nullptr, &size, 0, image.pixels.data(), 0, nullptr))
    throw Error(ErrorKind::io, path.string() + ": PNG encoding failed: " + png.message);
  std::vector<unsigned char> encoded(size);
  if (!png_image_write_to_memory(&png, encoded.data(), &size, 0, image.pixels.data(), 0, nullptr))
    throw Error(ErrorKind::io, path.string() + ": PNG encoding failed: " + png.message);
  write_file_atomically(path, [&](std::ostream& out) {
    out.write(reinterpret_cast<const char*>(encoded.data()), static_cast<std::streamsize>(size));
  });
}

Image8 read_png(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(ErrorKind::io, path.string() + ": cannot open for reading");
  std::vector<char> file((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());

  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_memory(&png, file.data(), file.size()))
    throw Error(ErrorKind::format, path.string() + ": not a readable PNG: " + png.message);
  // A header may claim gigapixels in a few bytes. Deflate packs at most 1032 bytes into one and a
  // pixel takes at least one bit, so refuse more pixels than that before allocating for them.
  const std::uint64_t pixel_count = std::uint64_t(png.width) * png.height;
  if (pixel_count / 8 > (std::uint64_t(file.size()) + 64) * 1032) {
    png_image_free(&png);
    throw Error(ErrorKind::format, path.string() + ": declares " + std::to_string(png.width) + " x " +
                                       std::to_string(png.height) + " pixels, more than its " +
                                       std::to_string(file.size()) + " bytes can hold");
  }
  // 16-bit files without a gAMA or sRGB chunk (what most tools write) hold display values:
  // scale them to 8 bits instead of taking them for linear light and gamma-encoding them.
  // (begin_read sets the flags from the file, so this goes after it.)
  png.flags |= PNG_IMAGE_FLAG_16BIT_sRGB;
  // Keep gray as gray and colour as RGB(A); everything comes out 8 bits per channel.
  const bool gray = (png.format & PNG_FORMAT_FLAG_COLOR) == 0;
  const bool alpha = (png.format & PNG_FORMAT_FLAG_ALPHA) != 0;
  Image8 image;
  image.width = static_cast<int>(png.width);
  image.height = static_cast<int>(png.height);
  if (gray && !alpha) {
    png.format = PNG_FORMAT_GRAY;
    image.channels = 1;
  } else if (alpha) {
    png.format = PNG_FORMAT_RGBA;
    image.channels = 4;
  } else {
    png.format = PNG_FORMAT_RGB;
    image.channels = 3;
  }
  image.pixels.resize(PNG_IMAGE_SIZE(png));
  if (!png_image_finish_read(&png, nullptr, image.pixels.data(), 0, nullptr)) {
    png_image_free(&png);
    throw Error(ErrorKind::format, path.string() + ": corrupt PNG: " + png.message);
  }
  return image;
}

}  // namespace dasray
