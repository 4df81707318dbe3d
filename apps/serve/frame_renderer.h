#pragma once
// Turns a view request into a packed frame message: renders (at reduced resolution while the
// view moves, DAS sampling unchanged), encodes (JPEG moving, PNG still) and adds the header.
#include <atomic>
#include <optional>
#include <string>
#include <vector>

#include "dasray/progressive.h"
#include "protocol.h"
#include "scan_store.h"

namespace dasray::serve {

// The resolution divisor of moving frames is adapted per client by the library's
// ResolutionGovernor so that a moving frame renders in about kMovingBudgetMs (30 frames/s with
// time left to encode and send). Lowering the resolution, not the sampling, keeps moving
// frames faithful to the still one.
inline constexpr double kMovingBudgetMs = 24;
// Below 1/4 of the canvas a moving frame blurs too much (measured: ~27 dB PSNR at 1/8 on the
// head CT); past that the frame rate drops instead.
inline constexpr int kMaxMovingDivisor = 4;
inline ResolutionGovernor make_moving_governor() { return ResolutionGovernor(kMovingBudgetMs, kMaxMovingDivisor); }

// One rendered view: the frame header (protocol.h's frame_header, with the projection) and the
// encoded picture (JPEG moving, PNG still).
struct RenderedView {
  nlohmann::json header;
  std::vector<std::uint8_t> bytes;
};

// Renders `view` on `scan`; nothing when `cancel` stopped the render. Throws Error for
// parameters the renderer refuses.
std::optional<RenderedView> render_view(const LoadedScan& scan, const ViewRequest& view, ResolutionGovernor& scale,
                                        const std::atomic<bool>& cancel, double queue_ms);

// The same as the binary frame message the WebSocket sends (header, then picture).
std::optional<std::string> render_frame(const LoadedScan& scan, const ViewRequest& view, ResolutionGovernor& scale,
                                        const std::atomic<bool>& cancel, double queue_ms);

// The pick message's answer (protocol.h): the surface point pixel (x, y) of `view` shows.
nlohmann::json pick_reply(const LoadedScan& scan, const ViewRequest& view, const PickRequest& pick);

}  // namespace dasray::serve
