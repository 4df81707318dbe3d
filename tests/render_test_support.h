#pragma once
// Image comparison used by render tests (the full metrics module has its own tests).
#include <algorithm>
#include <cmath>
#include <limits>

#include "dasray/camera.h"
#include "dasray/image.h"
#include "dasray/render.h"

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

struct DepthError {
  double worst = 0;  // largest |depth - analytic depth|, mm
  int checked = 0;   // pixels compared
};

// Compares an iso render's per-pixel depth with the analytic first hit of a sphere (world mm),
// skipping grazing rays (beyond 0.9 of the radius from the centre).
inline DepthError sphere_depth_error(const RenderResult& r, const Camera& camera, Vec3 centre, double radius) {
  DepthError e;
  for (int y = 0; y < camera.height(); ++y) {
    for (int x = 0; x < camera.width(); ++x) {
      const Ray ray = camera.ray(x, y);
      const Vec3 to_c = centre - ray.origin;
      const double along = dot(to_c, ray.direction), perp2 = dot(to_c, to_c) - along * along;
      if (perp2 > 0.81 * radius * radius) continue;
      const double analytic = along - std::sqrt(radius * radius - perp2);
      e.worst = std::max(e.worst, std::fabs(r.depth_mm[std::size_t(y) * camera.width() + x] - analytic));
      ++e.checked;
    }
  }
  return e;
}

// The same for make_sphere_distance(n, radius), whose sphere sits at the grid centre, seen by
// the camera `p` fits to the volume.
inline DepthError centred_sphere_depth_error(const RenderResult& r, const RenderParams& p, const Volume& v,
                                             double radius) {
  const Dims d = v.dims();
  const Vec3 centre{(d.x - 1) / 2.0, (d.y - 1) / 2.0, (d.z - 1) / 2.0};
  return sphere_depth_error(r, Camera::fit(p.camera, v, p.width, p.height), centre, radius);
}

}  // namespace dasray::test
