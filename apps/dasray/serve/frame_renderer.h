#pragma once
// Turns a view request into a packed frame message: renders (at reduced resolution while the
// view moves, DAS sampling unchanged), encodes (JPEG moving, PNG still) and adds the header.
#include <atomic>
#include <optional>
#include <string>

#include "protocol.h"
#include "scan_store.h"

namespace dasray::serve {

// The resolution divisor of moving frames, adapted per client so that a moving frame renders
// in about kMovingBudgetMs (30 frames/s with time left to encode and send). Lowering the
// resolution, not the sampling, keeps moving frames faithful to the still one.
class MovingScale {
 public:
  static constexpr double kMovingBudgetMs = 24;
  // Below 1/4 of the canvas a moving frame blurs too much (measured: ~27 dB PSNR at 1/8 on
  // the head CT); past that the frame rate drops instead.
  static constexpr int kMaxDivisor = 4;
  int divisor() const { return divisor_; }
  // Feeds the time a moving frame took at the current divisor.
  void update(double render_ms);

 private:
  int divisor_ = 2;
};

// Renders `view` on `scan`; returns the binary frame message, or nothing when `cancel` stopped
// the render. Throws Error for parameters the renderer refuses.
std::optional<std::string> render_frame(const LoadedScan& scan, const ViewRequest& view, MovingScale& scale,
                                        const std::atomic<bool>& cancel, double queue_ms);

}  // namespace dasray::serve
