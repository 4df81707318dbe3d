#pragma once
// Interactive rendering: while the camera moves, render fewer pixels (a resolution divisor)
// and scale the frame up; when it stops, render at full resolution. Sampling along each ray
// stays as configured (DAS stays DAS), so a moving frame differs from the still one only by
// its resolution. The divisor adapts to a frame-time budget.
#include "dasray/prepared_volume.h"
#include "dasray/render.h"

namespace dasray {

// The side, in pixels, of a frame rendered at `divisor`: side / divisor rounded up (so divisor
// times the reduced frame covers the full one), at least 1. The viewer sizes its moving frames
// with it too (it sends them reduced and the page scales them up).
inline int reduced_side(int side, int divisor) { return side <= divisor ? 1 : (side + divisor - 1) / divisor; }

// Renders reduced_side(width) x reduced_side(height) pixels and scales
// the image up bilinearly to params.width x params.height. Counters are those of the reduced
// render. divisor 1 is render() itself. Throws argument for a divisor outside 1..16.
RenderResult render_at_divisor(const PreparedVolume& volume, const TransferFunction& tf, const RenderParams& params,
                               int divisor);
RenderResult render_at_divisor(const Volume& volume, const TransferFunction& tf, const RenderParams& params,
                               int divisor);

// Bilinear upscale of a premultiplied RGBA image (pixel centres aligned, edges clamped).
ImageF upscale_bilinear(const ImageF& image, int width, int height);

// Chooses the divisor of moving frames so they fit `budget_ms`: the cost of a frame scales
// with its pixel count (1 / divisor^2), so each measured frame predicts the others.
class ResolutionGovernor {
 public:
  explicit ResolutionGovernor(double budget_ms = 33.0, int max_divisor = 8)
      : budget_ms_(budget_ms), max_divisor_(max_divisor) {}
  int divisor() const { return divisor_; }
  // Feeds the wall time of a frame rendered at divisor(); picks the next divisor.
  void record(double frame_ms);

 private:
  double budget_ms_;
  int max_divisor_;
  int divisor_ = 2;
};

}  // namespace dasray
