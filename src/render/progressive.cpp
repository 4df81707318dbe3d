#include "dasray/progressive.h"

#include <algorithm>
#include <cmath>

#include "dasray/error.h"

namespace dasray {

ImageF upscale_bilinear(const ImageF& image, int width, int height) {
  ImageF out{width, height, image.channels, std::vector<float>(std::size_t(width) * height * image.channels)};
  const double sx = double(image.width) / width, sy = double(image.height) / height;
  for (int y = 0; y < height; ++y) {
    const double fy = std::clamp((y + 0.5) * sy - 0.5, 0.0, double(image.height - 1));
    const int y0 = int(fy), y1 = std::min(y0 + 1, image.height - 1);
    const float wy = float(fy - y0);
    for (int x = 0; x < width; ++x) {
      const double fx = std::clamp((x + 0.5) * sx - 0.5, 0.0, double(image.width - 1));
      const int x0 = int(fx), x1 = std::min(x0 + 1, image.width - 1);
      const float wx = float(fx - x0);
      for (int c = 0; c < image.channels; ++c) {
        const float top = image.at(x0, y0, c) + (image.at(x1, y0, c) - image.at(x0, y0, c)) * wx;
        const float bottom = image.at(x0, y1, c) + (image.at(x1, y1, c) - image.at(x0, y1, c)) * wx;
        out.at(x, y, c) = top + (bottom - top) * wy;
      }
    }
  }
  return out;
}

RenderResult render_at_divisor(const PreparedVolume& volume, const TransferFunction& tf, const RenderParams& params,
                               int divisor) {
  if (divisor < 1 || divisor > 16) throw Error(ErrorKind::argument, "resolution divisor: expected 1..16");
  if (divisor == 1) return render(volume, tf, params);
  RenderParams reduced = params;
  reduced.width = reduced_side(params.width, divisor);
  reduced.height = reduced_side(params.height, divisor);
  RenderResult r = render(volume, tf, reduced);
  r.image = upscale_bilinear(r.image, params.width, params.height);
  r.depth_mm.clear();  // depths are per reduced pixel; a moving frame does not need them
  return r;
}

RenderResult render_at_divisor(const Volume& volume, const TransferFunction& tf, const RenderParams& params,
                               int divisor) {
  return render_at_divisor(PreparedVolume::borrow(volume), tf, params, divisor);
}

void ResolutionGovernor::record(double frame_ms) {
  if (!(frame_ms > 0)) return;
  // Predicted time at divisor d: frame_ms * (divisor / d)^2. Take the smallest d that fits.
  const double full_ms = frame_ms * double(divisor_) * double(divisor_);
  int d = 1;
  while (d < max_divisor_ && full_ms / (double(d) * d) > budget_ms_) ++d;
  divisor_ = d;
}

}  // namespace dasray
