#pragma once
// One pixel's ray of a view, marched exactly as render() marches it, without rendering the
// view: the same camera fit, box, crop, clip, jitter, preprocessing (classification, gradients,
// empty-space skipping, labels) and the mode's per-ray loop -- the scalar reference path, which
// the packet core matches bit for bit. The ray can be marched cut short at a depth, which is how
// the pick (surface_pick.h) reads the opacity a ray has gathered up to a point.
#include <functional>

#include "dasray/camera.h"
#include "dasray/prepared_volume.h"
#include "dasray/render.h"
#include "dasray/transfer_function.h"

namespace dasray {

struct PixelRay {
  bool met = false;                // the ray meets what the box, crop and clip keep
  Ray ray;                         // the world ray (origin: the eye, or the image plane when orthographic)
  double t_enter = 0, t_exit = 0;  // the interval it marches, mm along `ray`
  double isovalue = 0;             // the T the iso and DAS modes use
};

// What the march up to a depth gives: the pixel's premultiplied colour and, for the first-hit
// modes (and label surfaces), the hit's depth in mm along the ray (+inf on a miss).
struct PixelRaySample {
  Rgba color;
  float depth_mm = 0;
};

// march(t): the pixel's ray marched from its entry to min(t, t_exit) mm; march(+inf) is the
// pixel render() draws. Samples before t are placed as the whole march places them.
using PixelRayMarch = std::function<PixelRaySample(double t_limit_mm)>;
using PixelRayVisitor = std::function<void(const PixelRay& ray, const PixelRayMarch& march)>;

// Sets up the view `params` describes as render() does, then calls `visit` once with pixel
// (px, py)'s ray (py = 0 the top row) and its march, valid during the call. Throws argument on a
// pixel outside the image or bad parameters (as render() does), unsupported for a brick.
void probe_pixel_ray(const PreparedVolume& volume, const TransferFunction& tf, const RenderParams& params, int px,
                     int py, const PixelRayVisitor& visit);

}  // namespace dasray
