#include "frame_renderer.h"

#include <algorithm>
#include <chrono>

#include "dasray/render.h"
#include "frame_encoder.h"

namespace dasray::serve {

std::optional<std::string> render_frame(const LoadedScan& scan, const ViewRequest& view, ResolutionGovernor& scale,
                                        const std::atomic<bool>& cancel, double queue_ms) {
  RenderParams p = render_params_for(view);
  const int divisor = view.moving ? scale.divisor() : 1;
  p.width = reduced_side(view.width, divisor);
  p.height = reduced_side(view.height, divisor);
  p.cancel = &cancel;
  const TransferFunction tf = transfer_function_for(view, scan.volume, scan.default_preset);
  const RenderResult r = render(scan.volume, tf, p, &scan.gradients, &scan.cells);
  if (r.stats.cancelled) return std::nullopt;
  if (view.moving) scale.record(r.stats.times.total_ms);

  const auto encode_start = std::chrono::steady_clock::now();
  const Image8 rgb = to_rgb8(r.image);
  const std::vector<std::uint8_t> bytes = view.moving ? encode_jpeg(rgb, 90) : encode_png_fast(rgb);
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
  return pack_frame(frame_header(info), bytes);
}

}  // namespace dasray::serve
