// Why a render composited nothing: checked in the order a user is likeliest to have caused it.
#include <algorithm>
#include <cmath>

#include "dasray/first_picture.h"

namespace dasray {

bool image_is_empty(const ImageF& image) {
  for (std::size_t i = 3; i < image.pixels.size(); i += 4)
    if (image.pixels[i] > 0) return false;
  return true;
}

std::string empty_render_reason(const Volume& volume, const TransferFunction& tf, const RenderParams& p,
                                double isovalue_used) {
  const double lo = volume.value_min(), hi = volume.value_max();
  const std::string range = "the data range is " + number_text(lo) + ".." + number_text(hi);
  const Dims d = volume.dims();
  if (p.crop) {
    const Box b = crop_index_box(volume, p.crop);
    if (b.lo.x >= b.hi.x || b.lo.y >= b.hi.y || b.lo.z >= b.hi.z)
      return "the crop box " + number_text(p.crop->x0) + "," + number_text(p.crop->x1) + "," + number_text(p.crop->y0) +
             "," + number_text(p.crop->y1) + "," + number_text(p.crop->z0) + "," + number_text(p.crop->z1) +
             " keeps no voxel of the " + std::to_string(d.x) + "x" + std::to_string(d.y) + "x" + std::to_string(d.z) +
             " volume (indices 0.." + std::to_string(d.x - 1) + ", 0.." + std::to_string(d.y - 1) + ", 0.." +
             std::to_string(d.z - 1) + "); " + range;
  }
  if (p.clip) {
    // The plane keeps n.p <= d: if every corner of the (cropped) box is beyond it, nothing is left.
    const Box b = crop_index_box(volume, p.crop);
    bool any_kept = false;
    for (int c = 0; c < 8; ++c) {
      const Vec3 q{c & 1 ? b.hi.x : b.lo.x, c & 2 ? b.hi.y : b.lo.y, c & 4 ? b.hi.z : b.lo.z};
      const Vec3 w = volume.origin_mm() + volume.direction() * mul(q, volume.spacing_mm());
      any_kept = any_kept || dot(normalize(p.clip->normal), w) <= p.clip->d;
    }
    if (!any_kept) return "the clip plane removes the whole volume (it keeps n.p <= d); " + range;
  }
  const bool iso = p.mode == RenderMode::iso || p.mode == RenderMode::das_iso;
  if (iso && (isovalue_used < lo || isovalue_used > hi))
    return "the isovalue " + number_text(isovalue_used) + " is outside the data range " + number_text(lo) + ".." +
           number_text(hi);
  if (iso) return "no ray crosses the isovalue " + number_text(isovalue_used) + "; " + range;
  // The TF's opaque span: from the point before the first opaque one to the point after the last.
  const auto& pts = tf.points();
  double op_lo = NAN, op_hi = NAN;
  for (std::size_t i = 0; i < pts.size(); ++i)
    if (pts[i].color.a > 0) {
      if (std::isnan(op_lo)) op_lo = i == 0 ? -INFINITY : pts[i - 1].value;
      op_hi = i + 1 == pts.size() ? INFINITY : pts[i + 1].value;
    }
  if (p.mode == RenderMode::mip) {
    if (hi <= tf.value_lo())
      return "the MIP window starts at " + number_text(tf.value_lo()) + ", above all the data; " + range;
    return "no ray met a value above the MIP window's start " + number_text(tf.value_lo()) + "; " + range;
  }
  if (std::isnan(op_lo)) return "the transfer function '" + tf.name() + "' is transparent everywhere; " + range;
  if (op_hi <= lo || op_lo >= hi)
    return "the transfer function '" + tf.name() + "' is opaque only over " + number_text(op_lo) + ".." +
           number_text(op_hi) + ", outside the data; " + range;
  return "no ray met a visible sample (the view may miss the volume); " + range;
}

}  // namespace dasray
