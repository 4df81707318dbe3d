// Grayscale conversion (ITU-R BT.601 luma) and the foreground mask.
#include <cmath>
#include <string>

#include "dasray/error.h"
#include "dasray/metrics.h"

namespace dasray {

// BT.601 luma weights; the sum is evaluated in this order so the Python cross-check matches.
static double luma(double r, double g, double b) { return 0.299 * r + 0.587 * g + 0.114 * b; }

template <typename Image>
static GrayImage to_gray_impl(const Image& image, double scale, const char* what) {
  if (image.channels != 1 && image.channels != 3 && image.channels != 4)
    throw Error(ErrorKind::argument, std::string(what) + ": image has " + std::to_string(image.channels) +
                                         " channels, expected 1, 3 or 4");
  GrayImage out{image.width, image.height, {}};
  const std::size_t count = std::size_t(image.width) * std::size_t(image.height);
  out.values.resize(count);
  const int c = image.channels;
  for (std::size_t p = 0; p < count; ++p) {
    const auto* px = &image.pixels[p * c];
    out.values[p] = c == 1 ? scale * double(px[0]) : luma(scale * double(px[0]), scale * double(px[1]), scale * double(px[2]));
  }
  return out;
}

GrayImage to_gray(const Image8& image) { return to_gray_impl(image, 1.0, "to_gray"); }

GrayImage to_gray(const ImageF& image) { return to_gray_impl(image, 255.0, "to_gray"); }

Mask foreground_mask(const GrayImage& a, const GrayImage& b, double background, double threshold) {
  if (a.width != b.width || a.height != b.height)
    throw Error(ErrorKind::argument, "foreground_mask: images are " + std::to_string(a.width) + "x" +
                                         std::to_string(a.height) + " and " + std::to_string(b.width) + "x" +
                                         std::to_string(b.height) + ", expected the same size");
  Mask mask(a.values.size());
  for (std::size_t p = 0; p < mask.size(); ++p)
    mask[p] = std::abs(a.values[p] - background) > threshold || std::abs(b.values[p] - background) > threshold;
  return mask;
}

}  // namespace dasray
