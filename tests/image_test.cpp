// Image buffers and their files (dasray/image.h): to_rgb8's premultiplied "over" and rounding,
// the float dump's layout and its refusals, and PNG round trips for every channel count, the
// colour types other tools write (16-bit, palette, gray + alpha) and corrupt or truncated files.
#include <png.h>
#include <zlib.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "dasray/image.h"
#include "io_test_support.h"
#include "test_support.h"

namespace dasray {
namespace {

namespace fs = std::filesystem;
using test::error_from;

Image8 counting_image(int width, int height, int channels) {
  Image8 image{width, height, channels, {}};
  for (std::size_t i = 0; i < std::size_t(width) * height * channels; ++i)
    image.pixels.push_back(static_cast<std::uint8_t>((i * 37 + 11) % 256));
  return image;
}

void expect_one_line(const Error& e, ErrorKind kind, const std::string& expect) {
  EXPECT_EQ(e.kind(), kind) << e.what();
  EXPECT_NE(std::string(e.what()).find(expect), std::string::npos) << e.what();
  EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
}

// ---------------------------------------------------------------- to_rgb8

TEST(ToRgb8, PremultipliedOverTheBackgroundRoundedAndClamped) {
  ImageF f{3, 1, 4, {}};
  f.pixels = {0.5f, 0.25f, 0.0f, 0.5f,   // half-covered: colour + background * (1 - 0.5)
              1.0f, 0.0f, 0.3f, 1.0f,    // opaque: background hidden
              2.0f, -1.0f, 0.0f, 0.0f};  // out of range: 2.2 and -0.8 clamped, 0 + 0.2 kept
  const Image8 out = to_rgb8(f, 0.2f);
  ASSERT_EQ(out.width, 3);
  ASSERT_EQ(out.height, 1);
  ASSERT_EQ(out.channels, 3);
  const std::vector<int> expected = {int(std::lround(0.6 * 255)), int(std::lround(0.35 * 255)), int(std::lround(0.1 * 255)),
                                     255, 0, int(std::lround(0.3 * 255)),
                                     255, 0, int(std::lround(0.2 * 255))};
  for (std::size_t i = 0; i < expected.size(); ++i) EXPECT_EQ(out.pixels[i], expected[i]) << i;
  // Black background by default: a transparent pixel is black.
  EXPECT_EQ(to_rgb8(ImageF{1, 1, 4, {0, 0, 0, 0}}).pixels, (std::vector<std::uint8_t>{0, 0, 0}));
}

TEST(ToRgb8, RefusesOtherChannelCountsAndShortBuffers) {
  expect_one_line(error_from([] { to_rgb8(ImageF{1, 1, 3, {0, 0, 0}}); }), ErrorKind::argument, "4-channel");
  expect_one_line(error_from([] { to_rgb8(ImageF{2, 2, 4, {0, 0, 0, 0}}); }), ErrorKind::argument,
                  "buffer does not match");
}

// ---------------------------------------------------------------- float dump

TEST(FloatImage, RoundTripIsBitExactForEveryChannelCountAndTheLayoutIsAsDocumented) {
  const fs::path dir = test::temp_dir();
  for (int channels : {1, 3, 4}) {
    ImageF image{3, 2, channels, {}};
    for (int i = 0; i < 6 * channels; ++i) image.pixels.push_back(static_cast<float>(i) * 0.1f - 0.35f);
    image.pixels[0] = -0.0f;
    image.pixels[1] = std::numeric_limits<float>::infinity();
    image.pixels[2] = std::numeric_limits<float>::denorm_min();
    const fs::path path = dir / ("f" + std::to_string(channels) + ".bin");
    write_float_image(path, image);
    const std::string bytes = test::read_file(path);
    ASSERT_EQ(bytes.size(), 20u + 4u * image.pixels.size());
    EXPECT_EQ(bytes.substr(0, 8), "DASRAYF1");
    EXPECT_EQ(bytes.substr(8, 12), test::little_endian_bytes<std::int32_t>(3) + test::little_endian_bytes<std::int32_t>(2) +
                                       test::little_endian_bytes<std::int32_t>(channels));
    EXPECT_EQ(bytes.substr(20, 4), test::little_endian_bytes(image.pixels[0]));
    const ImageF back = read_float_image(path);
    EXPECT_EQ(back.width, 3);
    EXPECT_EQ(back.height, 2);
    EXPECT_EQ(back.channels, channels);
    ASSERT_EQ(back.pixels.size(), image.pixels.size());
    EXPECT_EQ(std::memcmp(back.pixels.data(), image.pixels.data(), image.pixels.size() * 4), 0);
  }
}

TEST(FloatImage, WriteRefusesABufferThatReadWouldRefuse) {
  const fs::path dir = test::temp_dir();
  expect_one_line(error_from([&] { write_float_image(dir / "a", ImageF{2, 2, 4, {1, 2, 3}}); }),
                  ErrorKind::argument, "buffer does not match");
  expect_one_line(error_from([&] { write_float_image(dir / "b", ImageF{1, 1, 2, {1, 2}}); }), ErrorKind::argument,
                  "2 channels");
  expect_one_line(error_from([&] { write_float_image(dir / "no" / "c", ImageF{1, 1, 1, {1}}); }), ErrorKind::io,
                  (dir / "no" / "c").string());
  EXPECT_TRUE(fs::is_empty(dir));
}

std::string float_header(std::int32_t w, std::int32_t h, std::int32_t c) {
  std::string s = "DASRAYF1";
  for (std::int32_t v : {w, h, c}) s.append(reinterpret_cast<const char*>(&v), 4);
  return s;
}

TEST(FloatImage, ReadRefusesMissingForeignImplausibleAndTruncatedFiles) {
  const fs::path dir = test::temp_dir();
  const auto refuse = [&](const std::string& bytes, ErrorKind kind, const std::string& expect) {
    test::write_file(dir / "x.bin", bytes);
    expect_one_line(error_from([&] { read_float_image(dir / "x.bin"); }), kind, expect);
  };
  expect_one_line(error_from([&] { read_float_image(dir / "missing.bin"); }), ErrorKind::io, "cannot open");
  refuse("", ErrorKind::format, "bad magic");
  refuse("DASRAYF2" + float_header(1, 1, 1).substr(8) + std::string(4, '\0'), ErrorKind::format, "bad magic");
  refuse(float_header(1, 1, 1).substr(0, 14), ErrorKind::format, "bad magic");  // header cut short
  refuse(float_header(0, 1, 1), ErrorKind::format, "implausible");
  refuse(float_header(1, -3, 1), ErrorKind::format, "implausible");
  refuse(float_header(70000, 1, 1), ErrorKind::format, "implausible");
  refuse(float_header(1, 1, 2) + std::string(8, '\0'), ErrorKind::format, "implausible");
  refuse(float_header(2, 2, 1) + std::string(15, '\0'), ErrorKind::format, "truncated");
  refuse(float_header(2, 2, 1) + std::string(17, '\0'), ErrorKind::format, "1 byte(s) after the pixels");
  // The largest plausible header on a tiny file: refused from the file size, before allocating
  // the 64 GiB it claims.
  refuse(float_header(65536, 65536, 4) + std::string(4, '\0'), ErrorKind::format, "truncated");
}

// ---------------------------------------------------------------- PNG

TEST(Png, RoundTripKeepsEveryByteForGrayRgbAndRgba) {
  const fs::path dir = test::temp_dir();
  for (int channels : {1, 3, 4}) {
    const Image8 image = counting_image(7, 5, channels);
    const fs::path path = dir / ("c" + std::to_string(channels) + ".png");
    write_png(path, image);
    EXPECT_EQ(test::read_file(path).substr(1, 3), "PNG");
    const Image8 back = read_png(path);
    EXPECT_EQ(back.width, 7);
    EXPECT_EQ(back.height, 5);
    EXPECT_EQ(back.channels, channels);
    EXPECT_EQ(back.pixels, image.pixels) << channels << " channels";
  }
}

TEST(Png, WriteRefusesBadBuffersAndUnwritablePathsLeavingNoFile) {
  const fs::path dir = test::temp_dir();
  expect_one_line(error_from([&] { write_png(dir / "a.png", counting_image(2, 2, 2)); }), ErrorKind::argument,
                  "cannot write a PNG with 2 channels, expected 1, 3 or 4");
  Image8 short_buffer = counting_image(4, 4, 3);
  short_buffer.pixels.pop_back();
  expect_one_line(error_from([&] { write_png(dir / "b.png", short_buffer); }), ErrorKind::argument,
                  "does not match its size");
  expect_one_line(error_from([&] { write_png(dir / "c.png", Image8{0, 0, 3, {}}); }), ErrorKind::argument,
                  "does not match its size");
  expect_one_line(error_from([&] { write_png(dir / "no" / "d.png", counting_image(2, 2, 3)); }), ErrorKind::io,
                  (dir / "no" / "d.png").string());
  EXPECT_TRUE(fs::is_empty(dir));
}

// Encodes with libpng's simplified writer in `format` (colormap formats take `colormap`).
std::string encode_png(png_uint_32 format, int width, int height, const void* pixels, const void* colormap = nullptr,
                       int colormap_entries = 0) {
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  png.width = static_cast<png_uint_32>(width);
  png.height = static_cast<png_uint_32>(height);
  png.format = format;
  png.colormap_entries = static_cast<png_uint_32>(colormap_entries);
  png_alloc_size_t size = 0;
  EXPECT_TRUE(png_image_write_to_memory(&png, nullptr, &size, 0, pixels, 0, colormap)) << png.message;
  std::string out(size, '\0');
  EXPECT_TRUE(png_image_write_to_memory(&png, out.data(), &size, 0, pixels, 0, colormap)) << png.message;
  out.resize(size);
  return out;
}

TEST(Png, GrayAlphaComesBackAsRgbaAndAPaletteIsExpanded) {
  const fs::path dir = test::temp_dir();
  const std::uint8_t ga[] = {10, 255, 200, 128, 0, 0};  // gray, alpha x 3 pixels
  test::write_file(dir / "ga.png", encode_png(PNG_FORMAT_GA, 3, 1, ga));
  const Image8 rgba = read_png(dir / "ga.png");
  ASSERT_EQ(rgba.channels, 4);
  // The simplified reader premultiplies nothing for 8-bit output: gray goes to r = g = b.
  EXPECT_EQ(rgba.pixels, (std::vector<std::uint8_t>{10, 10, 10, 255, 200, 200, 200, 128, 0, 0, 0, 0}));

  const std::uint8_t palette[] = {255, 0, 0, 0, 255, 0, 0, 0, 255};  // red, green, blue
  const std::uint8_t indices[] = {2, 0, 1, 1};
  test::write_file(dir / "pal.png", encode_png(PNG_FORMAT_RGB_COLORMAP, 2, 2, indices, palette, 3));
  EXPECT_EQ(test::read_file(dir / "pal.png")[25], 3) << "IHDR colour type: a palette file";
  const Image8 rgb = read_png(dir / "pal.png");
  ASSERT_EQ(rgb.channels, 3);
  EXPECT_EQ(rgb.pixels, (std::vector<std::uint8_t>{0, 0, 255, 255, 0, 0, 0, 255, 0, 0, 255, 0}));
}

// A 16-bit gray PNG as other tools write it (no gAMA or sRGB chunk), with libpng's full API.
std::string sixteen_bit_gray_png(const std::vector<std::uint16_t>& values) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  std::string out;
  png_set_write_fn(
      png, &out,
      [](png_structp p, png_bytep data, png_size_t n) {
        static_cast<std::string*>(png_get_io_ptr(p))->append(reinterpret_cast<const char*>(data), n);
      },
      nullptr);
  png_set_IHDR(png, info, static_cast<png_uint_32>(values.size()), 1, 16, PNG_COLOR_TYPE_GRAY, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  std::vector<png_byte> row;
  for (std::uint16_t v : values) row.push_back(static_cast<png_byte>(v >> 8)), row.push_back(static_cast<png_byte>(v));
  png_write_row(png, row.data());
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return out;
}

TEST(Png, SixteenBitIsScaledDownNotGammaEncoded) {
  const fs::path dir = test::temp_dir();
  test::write_file(dir / "g16.png", sixteen_bit_gray_png({0, 257 * 64, 32896, 65535}));
  const Image8 image = read_png(dir / "g16.png");
  ASSERT_EQ(image.channels, 1);
  // v / 257: 64 stays 64 (a linear-light reading would make it about 137).
  EXPECT_EQ(image.pixels, (std::vector<std::uint8_t>{0, 64, 128, 255}));
}

TEST(Png, ReadRefusesMissingForeignCorruptAndTruncatedFilesWithOneLine) {
  const fs::path dir = test::temp_dir();
  write_png(dir / "good.png", counting_image(16, 16, 3));
  const std::string good = test::read_file(dir / "good.png");
  const auto refuse = [&](const std::string& bytes, ErrorKind kind, const std::string& expect) {
    test::write_file(dir / "bad.png", bytes);
    expect_one_line(error_from([&] { read_png(dir / "bad.png"); }), kind, expect);
  };
  expect_one_line(error_from([&] { read_png(dir / "missing.png"); }), ErrorKind::io, "cannot open for reading");
  refuse("", ErrorKind::format, "not a readable PNG");
  refuse("GIF89a and more bytes than a PNG signature", ErrorKind::format, "not a readable PNG");
  refuse(good.substr(0, 20), ErrorKind::format, "not a readable PNG");           // inside IHDR
  refuse(good.substr(0, good.size() / 2), ErrorKind::format, "corrupt PNG");     // inside IDAT
  std::string flipped = good;
  flipped[good.find("IDAT") + 10] ^= 0x55;  // pixel data changed: its CRC no longer matches
  refuse(flipped, ErrorKind::format, "corrupt PNG");
}

// A header that claims more pixels than the file can hold (100000 x 100000 in 140
// bytes) is refused before the 30 GB buffer it asks for is allocated.
TEST(Png, AHeaderClaimingMorePixelsThanTheFileCanHoldIsRefused) {
  const fs::path dir = test::temp_dir();
  write_png(dir / "small.png", counting_image(16, 16, 3));
  std::string bytes = test::read_file(dir / "small.png");
  ASSERT_EQ(bytes.substr(12, 4), "IHDR");
  for (int at : {16, 20}) {  // width, height: big-endian 100000
    const std::uint32_t v = 100000;
    for (int b = 0; b < 4; ++b) bytes[at + b] = static_cast<char>((v >> (24 - 8 * b)) & 0xff);
  }
  const uLong crc = crc32(0, reinterpret_cast<const Bytef*>(bytes.data() + 12), 17);  // type + data
  for (int b = 0; b < 4; ++b) bytes[29 + b] = static_cast<char>((crc >> (24 - 8 * b)) & 0xff);
  test::write_file(dir / "huge.png", bytes);
  expect_one_line(error_from([&] { read_png(dir / "huge.png"); }), ErrorKind::format,
                  "declares 100000 x 100000 pixels, more than its " + std::to_string(bytes.size()) + " bytes can hold");
}

}  // namespace
}  // namespace dasray
