#include "frame_renderer.h"

#include <algorithm>
#include <chrono>

#include "dasray/prepared_volume.h"
#include "dasray/render.h"
#include "dasray/surface_pick.h"
#include "frame_encoder.h"

namespace dasray::serve {
namespace {

nlohmann::json vec(Vec3 v) { return {v.x, v.y, v.z}; }

// How the page maps a world point (LPS mm) to a canvas pixel of this frame, to draw the slice
// planes' outlines over it: with v = p - eye, a = dot(v, right) / dot(v, forward) (perspective)
// or dot(v, right) (orthographic), likewise b with up, and pixel x = (a - a0) / da (its
// centre at x + 0.5), y = (b - b0) / db. Taken from the camera's own rays, so it matches them.
nlohmann::json projection(const CameraParams& params, const Volume& volume, int width, int height) {
  const Camera cam = Camera::fit(params, volume, width, height);
  const auto coords = [&](const Ray& ray) {
    if (params.orthographic) {
      const Vec3 v = ray.origin - cam.eye();
      return std::pair{dot(v, cam.right()), dot(v, cam.up())};
    }
    const double z = dot(ray.direction, cam.forward());
    return std::pair{dot(ray.direction, cam.right()) / z, dot(ray.direction, cam.up()) / z};
  };
  const auto [a0, b0] = coords(cam.ray(0, 0));
  const auto [a1, b1] = coords(cam.ray(width - 1, height - 1));
  return {{"eye", vec(cam.eye())}, {"forward", vec(cam.forward())}, {"right", vec(cam.right())}, {"up", vec(cam.up())},
          {"ortho", params.orthographic}, {"a0", a0}, {"da", (a1 - a0) / (width - 1)}, {"b0", b0},
          {"db", (b1 - b0) / (height - 1)}};
}

// The label surfaces the view shows (drawn in the fixed mode, the renderer's rule, render.h),
// set on `p`; the scene returned keeps them alive.
std::shared_ptr<const LabelScene> attach_labels(const LoadedScan& scan, const ViewRequest& view, RenderParams* p) {
  if (!scan.labels || !view.labels.show || p->mode != RenderMode::fixed) return nullptr;
  std::shared_ptr<const LabelScene> scene = scan.labels->scene_for(label_colors_for(scan.labels->colors, view.labels));
  p->labels = scene.get();
  return scene;
}

}  // namespace

std::optional<RenderedView> render_view(const LoadedScan& scan, const ViewRequest& view, ResolutionGovernor& scale,
                                        const std::atomic<bool>& cancel, double queue_ms) {
  RenderParams p = render_params_for(view, scan.volume);
  const int divisor = view.moving ? scale.divisor() : 1;
  p.width = reduced_side(view.width, divisor);
  p.height = reduced_side(view.height, divisor);
  p.cancel = &cancel;
  const TransferFunction tf = transfer_function_for(view, scan.volume, scan.default_preset);
  const std::shared_ptr<const LabelScene> scene = attach_labels(scan, view, &p);
  const RenderResult r = render(*scan.prepared, tf, p);
  if (r.stats.cancelled) return std::nullopt;
  if (view.moving) scale.record(r.stats.times.total_ms);

  const auto encode_start = std::chrono::steady_clock::now();
  const Image8 rgb = to_rgb8(r.image);
  std::vector<std::uint8_t> bytes = view.moving ? encode_jpeg(rgb, 90) : encode_png_fast(rgb);
  FrameInfo info;
  info.seq = view.seq;
  info.moving = view.moving;
  info.width = p.width;
  info.height = p.height;
  info.canvas_width = view.width;
  info.canvas_height = view.height;
  info.format = view.moving ? "jpeg" : "png";
  info.scan_id = scan.id;
  info.queue_ms = queue_ms;
  info.stats = r.stats;
  info.encode_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - encode_start).count();
  nlohmann::json header = frame_header(info);
  header["projection"] = projection(p.camera, scan.volume, view.width, view.height);
  header["labels"] = p.labels != nullptr;
  return RenderedView{std::move(header), std::move(bytes)};
}

std::optional<std::string> render_frame(const LoadedScan& scan, const ViewRequest& view, ResolutionGovernor& scale,
                                        const std::atomic<bool>& cancel, double queue_ms) {
  std::optional<RenderedView> r = render_view(scan, view, scale, cancel, queue_ms);
  if (!r) return std::nullopt;
  return pack_frame(r->header, r->bytes);
}

nlohmann::json pick_reply(const LoadedScan& scan, const ViewRequest& view, const PickRequest& pick) {
  RenderParams p = render_params_for(view, scan.volume);
  const TransferFunction tf = transfer_function_for(view, scan.volume, scan.default_preset);
  const std::shared_ptr<const LabelScene> scene = attach_labels(scan, view, &p);  // what the picture shows
  const SurfacePick hit = pick_surface(*scan.prepared, tf, p, pick.x, pick.y);
  nlohmann::json j{{"type", "pick"}, {"seq", view.seq}, {"hit", hit.hit}, {"isovalue", hit.isovalue},
                   {"rule", pick_rule_name(hit.rule)}, {"scan_id", scan.id}};
  if (hit.hit) {
    j["point"] = vec(hit.point_mm);
    j["depth_mm"] = hit.depth_mm;
  }
  return j;
}

}  // namespace dasray::serve
