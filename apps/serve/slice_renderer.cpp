#include "slice_renderer.h"

#include <chrono>
#include <cmath>

#include "dasray/slice_stats.h"
#include "frame_encoder.h"
#include "protocol.h"

namespace dasray::serve {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }
nlohmann::json vec(Vec3 v) { return {v.x, v.y, v.z}; }

// Where the plane sits among the voxel planes along the axis nearest its normal: the index of
// the nearest one, how many there are, the positions of the first and last and their spacing.
struct PlaneIndex {
  std::int64_t index = 0, count = 1;
  double first = 0, last = 0, step = 1;
};

PlaneIndex plane_index(const Volume& volume, const SlicePlane& plane, double position) {
  const Vec3 n = plane.normal();
  int axis = 0;
  for (int a = 1; a < 3; ++a)
    if (std::fabs(dot(volume.direction().column(a), n)) > std::fabs(dot(volume.direction().column(axis), n))) axis = a;
  PlaneIndex p;
  const Dims d = volume.dims();
  p.count = axis == 0 ? d.x : axis == 1 ? d.y : d.z;
  p.first = plane_position_of_index(volume, plane, 0);
  p.last = plane_position_of_index(volume, plane, p.count - 1);
  p.step = p.count > 1 ? (p.last - p.first) / double(p.count - 1) : volume.spacing_mm()[axis];
  p.index = std::llround((position - p.first) / p.step);
  return p;
}

}  // namespace

std::string render_slice(const LoadedScan& scan, const SliceRequest& r, double queue_ms) {
  const auto start = Clock::now();
  const SlicePlane plane = slice_plane_for(r, scan.volume);
  const SliceImage slice = reslice(scan.volume, plane, reslice_params_for(r));
  const double window = r.window.value_or(scan.slice_window.width);
  const double level = r.level.value_or(scan.slice_window.center);
  Image8 image = window_level(slice, window, level);
  const bool labelled = scan.labels && r.labels.show;
  if (labelled)
    image = overlay_labels(image, slice, scan.labels->labels, label_colors_for(scan.labels->colors, r.labels),
                           r.labels.fill_opacity);
  const double render_ms = ms_since(start);
  const auto encode_start = Clock::now();
  const bool raw = r.encoding == "raw";
  std::vector<std::uint8_t> bytes = raw ? std::move(image.pixels) : encode_png_fast(image);
  const double position = dot(plane.point, plane.axis);
  const PlaneIndex pi = plane_index(scan.volume, plane, position);
  const nlohmann::json header = {{"type", "slice"},
                                 {"seq", r.seq},
                                 {"plane", r.plane},
                                 {"width", slice.width},
                                 {"height", slice.height},
                                 {"pixel_mm", slice.pixel_mm},
                                 {"origin", vec(slice.origin_mm)},
                                 {"right", vec(slice.right)},
                                 {"down", vec(slice.down)},
                                 {"axis", vec(plane.axis)},
                                 {"position_mm", position},
                                 {"index", pi.index},
                                 {"index_count", pi.count},
                                 {"position_range", {std::min(pi.first, pi.last), std::max(pi.first, pi.last)}},
                                 {"step_mm", std::fabs(pi.step)},
                                 {"slab_mm", r.slab_mm},
                                 {"slab_mode", r.slab_mode},
                                 {"slab_planes", slice.slab_planes},
                                 {"window", window},
                                 {"level", level},
                                 {"labels", labelled},
                                 {"format", r.encoding},
                                 {"channels", image.channels},
                                 {"scan_id", scan.id},
                                 {"render_ms", render_ms},
                                 {"encode_ms", ms_since(encode_start)},
                                 {"queue_ms", queue_ms}};
  return pack_frame(header, bytes);
}

nlohmann::json roi_reply(const LoadedScan& scan, const SliceRequest& r) {
  const SlicePlane plane = slice_plane_for(r, scan.volume);
  const SliceImage slice = reslice(scan.volume, plane, reslice_params_for(r));
  const RegionStats s = circle_stats(slice, r.roi_centre_mm, r.roi_radius_mm);
  return {{"type", "roi"},
          {"seq", r.seq},
          {"plane", r.plane},
          {"position_mm", dot(plane.point, plane.axis)},
          {"centre", vec(r.roi_centre_mm)},
          {"radius", r.roi_radius_mm},
          {"count", s.count},
          {"mean", s.mean},
          {"sd", s.sd},
          {"min", s.min},
          {"max", s.max},
          {"area_mm2", s.area_mm2},
          {"units", scan.hounsfield ? "HU" : ""}};
}

}  // namespace dasray::serve
