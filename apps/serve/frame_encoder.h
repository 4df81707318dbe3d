#pragma once
// Frame encoders for the viewer: JPEG (libjpeg-turbo, ~0.5 ms a 512² frame) while the view
// moves, and lossless PNG with fast settings (zlib level 1, SUB filter: 4-9 ms instead of the
// 24-88 ms of libpng's defaults, ../shared/research/viewer-python.md §2b) when it is still.
#include <cstdint>
#include <vector>

#include "dasray/image.h"

namespace dasray::serve {

// 8-bit RGB in (PNG: or grey), encoded bytes out; throw Error(io) when the library fails.
std::vector<std::uint8_t> encode_jpeg(const Image8& rgb, int quality = 85);
std::vector<std::uint8_t> encode_png_fast(const Image8& rgb);

}  // namespace dasray::serve
