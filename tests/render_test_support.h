#pragma once
// Image comparison used by render tests (the full metrics module has its own tests).
#include <cmath>
#include <limits>

#include "dasray/image.h"

namespace dasray::test {

// PSNR (dB) between two premultiplied RGBA float images after 8-bit RGB conversion over black.
inline double psnr_rgb8(const ImageF& a, const ImageF& b) {
  const Image8 x = to_rgb8(a), y = to_rgb8(b);
  double sum = 0;
  for (std::size_t i = 0; i < x.pixels.size(); ++i) {
    const double d = double(x.pixels[i]) - double(y.pixels[i]);
    sum += d * d;
  }
  const double mse = sum / double(x.pixels.size());
  return mse == 0 ? std::numeric_limits<double>::infinity() : 10 * std::log10(255.0 * 255.0 / mse);
}

}  // namespace dasray::test
