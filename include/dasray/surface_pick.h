#pragma once
// A point pick on the rendered surface: the world point one pixel of a view shows, found as the
// first crossing of the isovalue along that pixel's ray -- the hit the iso and DAS-iso modes
// draw, and the surface a DAS render shows. The viewer moves its crosshair there.
#include "dasray/camera.h"
#include "dasray/prepared_volume.h"
#include "dasray/render.h"
#include "dasray/transfer_function.h"
#include "dasray/volume.h"

namespace dasray {

struct SurfacePick {
  bool hit = false;
  Vec3 point_mm;          // world (LPS mm) position of the hit; unset on a miss
  double depth_mm = 0;    // from the ray origin (the eye, or the image plane when orthographic)
  double isovalue = 0;    // the T the search used
};

// Pixel (px, py) (py = 0 the top row) of the view `params` describes (its camera, size, crop and
// clip; the isovalue is params.isovalue, else the TF's first opaque value, as render() chooses):
// renders that view in the iso mode and reads the pixel's depth, so the point is exactly where
// the renderer finds the surface. Throws argument when the pixel is outside the image.
// The prepared form reuses the volume's kept macrocells (an interactive caller keeps one).
SurfacePick pick_surface(const PreparedVolume& volume, const TransferFunction& tf, const RenderParams& params, int px,
                         int py);
SurfacePick pick_surface(const Volume& volume, const TransferFunction& tf, const RenderParams& params, int px, int py);

}  // namespace dasray
