#pragma once
// Crop box and clip plane: both only narrow a ray's [t_enter, t_exit] interval before it is
// marched, so every mode honours them and no sample is spent outside what is kept.
//
// Cut faces are not shaded specially: a ray entering the kept region through a cut starts
// compositing there, and the distance functions (eq. 15-19) measure depth from that new entry.
#include <algorithm>
#include <cmath>
#include <string>

#include "dasray/camera.h"
#include "dasray/error.h"
#include "dasray/first_picture.h"
#include "dasray/render.h"
#include "ray_context.h"

namespace dasray {

// Throws argument for a crop box with x0 > x1 (or NaN) on any axis, or a clip plane with a
// zero or non-finite normal or offset.
inline void validate_clip(const RenderParams& p) {
  if (p.crop) {
    const CropBox& c = *p.crop;
    const double lo[3] = {c.x0, c.y0, c.z0}, hi[3] = {c.x1, c.y1, c.z1};
    for (int a = 0; a < 3; ++a)
      if (!(std::isfinite(lo[a]) && std::isfinite(hi[a]) && lo[a] <= hi[a]))
        throw Error(ErrorKind::argument, std::string("crop box: expected finite ") + "xyz"[a] + "0 <= " + "xyz"[a] +
                                             "1, got " + number_text(lo[a]) + ", " + number_text(hi[a]));
  }
  if (p.clip) {
    const ClipPlane& c = *p.clip;
    if (!(std::isfinite(length(c.normal)) && length(c.normal) > 0 && std::isfinite(c.d)))
      throw Error(ErrorKind::argument, "clip plane: expected a finite non-zero normal and a finite offset");
  }
}

class RayClip {
 public:
  explicit RayClip(const RenderParams& p) {
    if (p.crop) {
      const CropBox& c = *p.crop;
      crop_ = Box{{c.x0 - 0.5, c.y0 - 0.5, c.z0 - 0.5}, {c.x1 + 0.5, c.y1 + 0.5, c.z1 + 0.5}};
      has_crop_ = true;
    }
    if (p.clip) {
      clip_ = *p.clip;
      has_clip_ = true;
    }
  }

  // Narrows [*t_enter, *t_exit] (world mm along both rays) to the crop box, met by the
  // index-space ray, and to the kept side of the clip plane, met by the world ray. Returns
  // false when nothing of the interval is left.
  bool narrow(const IndexRay& index_ray, const Ray& world_ray, double* t_enter, double* t_exit) const {
    if (has_crop_) {
      const Ray r{{index_ray.origin.x, index_ray.origin.y, index_ray.origin.z},
                  {index_ray.direction.x, index_ray.direction.y, index_ray.direction.z}};
      double c0, c1;
      if (!intersect_box(r, crop_, &c0, &c1)) return false;
      *t_enter = std::max(*t_enter, c0);
      *t_exit = std::min(*t_exit, c1);
    }
    if (has_clip_) {
      // n . (o + t d) <= d_offset  <=>  t a <= b  with a = n . d, b = d_offset - n . o.
      const double a = dot(clip_.normal, world_ray.direction);
      const double b = clip_.d - dot(clip_.normal, world_ray.origin);
      if (a > 0) *t_exit = std::min(*t_exit, b / a);
      else if (a < 0) *t_enter = std::max(*t_enter, b / a);
      else if (b < 0) return false;  // parallel to the plane, on the removed side
    }
    return *t_exit > *t_enter;
  }

 private:
  Box crop_{};
  ClipPlane clip_{};
  bool has_crop_ = false, has_clip_ = false;
};

}  // namespace dasray
