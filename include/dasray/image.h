#pragma once
// Image buffers and their files: 8-bit PNG (libpng) and a float dump for the metrics.
#include <cstdint>
#include <filesystem>
#include <vector>

namespace dasray {

// Interleaved 8-bit image with 1 (gray), 3 (RGB) or 4 (RGBA) channels, rows top to bottom.
struct Image8 {
  int width = 0, height = 0, channels = 0;
  std::vector<std::uint8_t> pixels;
  std::uint8_t& at(int x, int y, int c) { return pixels[(std::size_t(y) * width + x) * channels + c]; }
  std::uint8_t at(int x, int y, int c) const {
    return pixels[(std::size_t(y) * width + x) * channels + c];
  }
};

// Interleaved float image, same layout as Image8. Render output is premultiplied RGBA in [0,1].
struct ImageF {
  int width = 0, height = 0, channels = 0;
  std::vector<float> pixels;
  float& at(int x, int y, int c) { return pixels[(std::size_t(y) * width + x) * channels + c]; }
  float at(int x, int y, int c) const { return pixels[(std::size_t(y) * width + x) * channels + c]; }
};

// Premultiplied RGBA float -> 8-bit RGB composited over `background` (0..1 gray), rounded.
Image8 to_rgb8(const ImageF& rgba, float background = 0.0f);

// Writes an 8-bit gray/RGB/RGBA PNG atomically (temporary file, then rename); throws io.
void write_png(const std::filesystem::path& path, const Image8& image);
// Reads any PNG as 8-bit (16-bit is scaled down, palette expanded); throws io or format.
Image8 read_png(const std::filesystem::path& path);

// Float dump: the 16-byte header "DASRAYF1" + int32 width, height, then int32 channels and
// little-endian float32 pixels. Written atomically; read back with read_float_image.
void write_float_image(const std::filesystem::path& path, const ImageF& image);
ImageF read_float_image(const std::filesystem::path& path);

}  // namespace dasray
