#pragma once
// A point pick on the rendered picture: the world point one pixel of a view shows, found on that
// pixel's own ray (pixel_ray.h: one ray marched as render() marches it, not the whole view), by
// the rule Slicer and VolView use for what the eye takes as "the surface" in each mode:
//   iso, das-iso        the first hit, the surface drawn;
//   fixed, das, additive the depth where the ray's accumulated opacity first reaches 0.5, or,
//                        where it never does, the middle of the stretch that adds the most
//                        opacity (the point of maximum contribution);
//   mip / minip         the first point where the ray reaches its largest / smallest value
//                        as shown (windowed: a saturated pixel gives its first saturated point);
//   aip                 the middle of the ray's kept interval (a mean has no depth).
// A ray that misses, or gathers no opacity (a blank pixel), is no hit. The viewer moves its
// crosshair to the point.
#include "dasray/camera.h"
#include "dasray/prepared_volume.h"
#include "dasray/render.h"
#include "dasray/transfer_function.h"
#include "dasray/volume.h"

namespace dasray {

enum class PickRule { none, first_hit, half_opacity, max_contribution, extreme_value, middle };

struct SurfacePick {
  bool hit = false;
  Vec3 point_mm;          // world (LPS mm) position of the hit; unset on a miss
  double depth_mm = 0;    // from the ray origin (the eye, or the image plane when orthographic)
  double isovalue = 0;    // the T of the iso and DAS modes
  PickRule rule = PickRule::none;  // which rule placed the point (none on a miss)
};

// "first hit", "opacity 0.5", "max contribution", "extreme value", "middle" or "none".
const char* pick_rule_name(PickRule rule);

// Pixel (px, py) (py = 0 the top row) of the view `params` describes (its mode, camera, size,
// crop, clip and labels). Depths are found by bisection on the cut march to 1e-3 mm; within a
// sample step the point is where the march's own sampling puts the change. Throws argument when
// the pixel is outside the image. The prepared form reuses the volume's kept parts.
SurfacePick pick_surface(const PreparedVolume& volume, const TransferFunction& tf, const RenderParams& params, int px,
                         int py);
SurfacePick pick_surface(const Volume& volume, const TransferFunction& tf, const RenderParams& params, int px, int py);

}  // namespace dasray
