#pragma once
// Transfer functions: piecewise-linear colour and opacity over the data value, CT presets,
// JSON files, window/level, and the float lookup table the per-sample loop reads.
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "dasray/volume.h"

namespace dasray {

struct Rgba {
  float r = 0, g = 0, b = 0, a = 0;
};

// A control point. `opacity` is the opacity of a slab one voxel thick (the smallest spacing);
// the renderer corrects it for the actual step length.
struct TfPoint {
  double value;
  Rgba color;  // r, g, b in [0,1]; a = opacity per voxel in [0,1]
};

// A node of the gradient-magnitude opacity: at |gradient| = magnitude (data units per mm),
// each sample's opacity is multiplied by `opacity` (piecewise linear between nodes, constant
// beyond the ends), as Slicer's and VTK's gradientOpacity is.
struct GradientOpacityPoint {
  double magnitude;
  float opacity;
};

class TransferFunction {
 public:
  TransferFunction() = default;
  // Throws argument when there are no points, values are unsorted or NaN, or a colour or
  // opacity is outside [0, 1].
  explicit TransferFunction(std::vector<TfPoint> points, std::string name = "custom");

  // Linear between neighbouring points, constant beyond the ends.
  Rgba evaluate(double value) const;
  const std::vector<TfPoint>& points() const { return points_; }
  const std::string& name() const { return name_; }
  double value_lo() const { return points_.front().value; }
  double value_hi() const { return points_.back().value; }
  // The smallest value whose opacity is > 0 (the natural isovalue for first-hit modes).
  double first_opaque_value() const;

  // Gradient-magnitude opacity; empty (the default) means a factor of 1 everywhere. Throws
  // argument when magnitudes are unsorted, negative or NaN, or an opacity is outside [0, 1].
  void set_gradient_opacity(std::vector<GradientOpacityPoint> points);
  const std::vector<GradientOpacityPoint>& gradient_opacity() const { return gradient_opacity_; }
  // True when some node is below 1 (a constant 1, Slicer's usual "4 0 1 255 1", changes nothing).
  bool has_gradient_opacity() const;
  float gradient_factor(double magnitude) const;

 private:
  std::vector<TfPoint> points_;
  std::string name_;
  std::vector<GradientOpacityPoint> gradient_opacity_;
};

// Names: ct-bone, ct-soft (skin and soft tissue), ct-angio, ct-lung (HU), and gray
// (a ramp over the volume's value range, for MRI and non-HU data).
std::vector<std::string> preset_names();
// Throws argument for an unknown name (the message lists the valid ones).
TransferFunction make_preset(std::string_view name, const Volume& volume);

// A grey ramp from transparent black at level - width/2 to opaque-ish white at
// level + width/2 (radiology window/level, in data units). Throws argument if width <= 0.
TransferFunction make_window(double level, double width, float max_opacity = 0.08f);

// {"name": "...", "points": [{"value": -1000, "color": [r,g,b], "opacity": 0.0}, ...]}
// Throws io or format naming the file and the offending point.
TransferFunction load_transfer_function(const std::filesystem::path& path);

// Classification table: `entries` RGBA at evenly spaced values over [value_lo, value_hi].
// Opacity is stored as extinction per voxel, sigma = -ln(1 - a), so that any step length d
// (in voxels) gives alpha = 1 - exp(-sigma d) exactly (Beer–Lambert).
struct TfTable {
  float value_lo = 0, scale = 0;  // index = (v - value_lo) * scale
  std::vector<Rgba> entries;      // .a holds sigma, not alpha
  // Builds a table of `size` entries over the TF's domain, widened to [lo, hi] if given.
  static TfTable build(const TransferFunction& tf, double lo, double hi, int size = 4096);

  // Index of the nearest entry; values outside the domain clamp to the end entries.
  std::uint32_t index(float v) const {
    float x = (v - value_lo) * scale;
    x = x < 0.0f ? 0.0f : x;
    const float last = static_cast<float>(entries.size() - 1);
    x = x > last ? last : x;
    return static_cast<std::uint32_t>(x + 0.5f);
  }
  const Rgba& lookup(float v) const { return entries[index(v)]; }
};

}  // namespace dasray
