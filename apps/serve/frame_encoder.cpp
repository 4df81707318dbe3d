#include "frame_encoder.h"

#include <png.h>
#include <turbojpeg.h>
#include <zlib.h>

#include <csetjmp>
#include <memory>
#include <string>

#include "dasray/error.h"

namespace dasray::serve {

std::vector<std::uint8_t> encode_jpeg(const Image8& rgb, int quality) {
  if (rgb.channels != 3) throw Error(ErrorKind::argument, "JPEG frames are RGB");
  const std::unique_ptr<void, int (*)(tjhandle)> tj(tjInitCompress(), tjDestroy);
  if (!tj) throw Error(ErrorKind::io, "cannot start the JPEG encoder");
  unsigned char* buffer = nullptr;
  unsigned long size = 0;
  if (tjCompress2(tj.get(), rgb.pixels.data(), rgb.width, 0, rgb.height, TJPF_RGB, &buffer, &size, TJSAMP_420,
                  quality, TJFLAG_FASTDCT) != 0) {
    const std::string why = tjGetErrorStr2(tj.get());
    tjFree(buffer);
    throw Error(ErrorKind::io, "JPEG encoding failed: " + why);
  }
  std::vector<std::uint8_t> out(buffer, buffer + size);
  tjFree(buffer);
  return out;
}

namespace {

void append_bytes(png_structp png, png_bytep data, png_size_t length) {
  auto* out = static_cast<std::vector<std::uint8_t>*>(png_get_io_ptr(png));
  out->insert(out->end(), data, data + length);
}

}  // namespace

std::vector<std::uint8_t> encode_png_fast(const Image8& rgb) {
  if (rgb.channels != 3 && rgb.channels != 1) throw Error(ErrorKind::argument, "PNG frames are RGB or grey");
  std::vector<std::uint8_t> out;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!info) {
    png_destroy_write_struct(&png, nullptr);
    throw Error(ErrorKind::io, "cannot start the PNG encoder");
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    throw Error(ErrorKind::io, "PNG encoding failed");
  }
  png_set_write_fn(png, &out, append_bytes, nullptr);
  png_set_compression_level(png, 1);
  // Run-length matches only: a render's SUB-filtered rows are mostly runs (the background, flat
  // shading), so this is as small as level 1's hashed matches (248 vs 252 KB for Cranium at
  // 1280x800) and faster to find; still lossless.
  png_set_compression_strategy(png, Z_RLE);
  png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);
  png_set_IHDR(png, info, rgb.width, rgb.height, 8, rgb.channels == 1 ? PNG_COLOR_TYPE_GRAY : PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_BASE, PNG_FILTER_TYPE_BASE);
  png_write_info(png, info);
  for (int y = 0; y < rgb.height; ++y)
    png_write_row(png, const_cast<png_bytep>(&rgb.pixels[std::size_t(y) * rgb.width * rgb.channels]));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return out;
}

}  // namespace dasray::serve
