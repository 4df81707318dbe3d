// Labels over a slice: a translucent fill and an opaque outline per label, as Slicer's and
// ITK-SNAP's slice views show segmentations.
#include <cmath>

#include "dasray/error.h"
#include "dasray/label_map.h"

namespace dasray {

Image8 overlay_labels(const Image8& grey, const SliceImage& slice, const Volume& labels, const LabelColors& colors,
                      double fill_opacity) {
  if (grey.width != slice.width || grey.height != slice.height || (grey.channels != 1 && grey.channels != 3))
    throw Error(ErrorKind::argument, "overlay_labels: the grey image is not the slice's (size or channels)");
  if (!(fill_opacity >= 0 && fill_opacity <= 1))
    throw Error(ErrorKind::argument, "overlay_labels: fill opacity " + std::to_string(fill_opacity) + ": expected 0..1");
  const int w = slice.width, h = slice.height;
  std::vector<int> label(std::size_t(w) * h);
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c) {
      const Vec3 p = slice.origin_mm + slice.right * (c * slice.pixel_mm) + slice.down * (r * slice.pixel_mm);
      label[std::size_t(r) * w + c] = label_at_world(labels, p);
    }
  Image8 out{w, h, 3, std::vector<std::uint8_t>(std::size_t(w) * h * 3)};
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c) {
      const int l = label[std::size_t(r) * w + c];
      for (int ch = 0; ch < 3; ++ch) out.at(c, r, ch) = grey.at(c, r, grey.channels == 1 ? 0 : ch);
      if (l == 0) continue;
      const LabelStyle s = colors.style(l);
      if (!s.visible || !(s.opacity > 0)) continue;
      const auto other = [&](int cc, int rr) {
        return cc >= 0 && rr >= 0 && cc < w && rr < h && label[std::size_t(rr) * w + cc] != l;
      };
      const bool edge = other(c - 1, r) || other(c + 1, r) || other(c, r - 1) || other(c, r + 1) || c == 0 ||
                        r == 0 || c == w - 1 || r == h - 1;
      const double a = edge ? 1.0 : fill_opacity * s.opacity;
      const float rgb[3] = {s.r, s.g, s.b};
      for (int ch = 0; ch < 3; ++ch) {
        const double v = (1 - a) * out.at(c, r, ch) + a * 255.0 * rgb[ch];
        out.at(c, r, ch) = static_cast<std::uint8_t>(std::lround(v));
      }
    }
  return out;
}

}  // namespace dasray
