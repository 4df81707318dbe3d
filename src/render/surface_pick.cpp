#include "dasray/surface_pick.h"

#include <cmath>
#include <string>

#include "dasray/error.h"

namespace dasray {

SurfacePick pick_surface(const PreparedVolume& prepared, const TransferFunction& tf, const RenderParams& params, int px,
                         int py) {
  const Volume& volume = prepared.volume();
  if (px < 0 || py < 0 || px >= params.width || py >= params.height)
    throw Error(ErrorKind::argument, "pick at pixel (" + std::to_string(px) + ", " + std::to_string(py) +
                                         ") is outside the " + std::to_string(params.width) + "x" +
                                         std::to_string(params.height) + " image");
  // The whole view in the iso mode: its rays are the view's own, so the pixel's depth is the
  // renderer's. Unshaded, so no gradient table is built; a pick is one click, not a drag.
  RenderParams p = params;
  p.mode = RenderMode::iso;
  p.shading.enabled = false;
  p.labels = nullptr;
  p.enhance = false;
  p.cancel = nullptr;
  const RenderResult r = render(prepared, tf, p);
  SurfacePick pick;
  pick.isovalue = r.stats.isovalue;
  const float depth = r.depth_mm[std::size_t(py) * p.width + px];
  if (!std::isfinite(depth)) return pick;
  const Ray ray = Camera::fit(p.camera, volume, p.width, p.height).ray(px, py);
  pick.hit = true;
  pick.depth_mm = depth;
  pick.point_mm = ray.origin + ray.direction * double(depth);
  return pick;
}

SurfacePick pick_surface(const Volume& volume, const TransferFunction& tf, const RenderParams& params, int px, int py) {
  return pick_surface(PreparedVolume::borrow(volume), tf, params, px, py);
}

}  // namespace dasray
