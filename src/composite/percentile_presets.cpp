// Presets for data without physical units (MR, 8-bit CT, industrial CT): defined relative to
// robust percentiles of the foreground histogram (value_stats), so that the same rule gives a
// bright picture whatever the scanner's scale. Colours stay light at the low end, so that iso
// modes (which take the TF's colour at the isovalue) show a light surface, not a dark one.
#include <algorithm>

#include "dasray/first_picture.h"

namespace dasray {

TransferFunction make_ramp_preset(double lo, double hi, float max_opacity, std::string name) {
  if (!(hi > lo)) hi = lo + 1;
  // 0.70 at the isovalue end: lit face-on (ambient 0.25 + diffuse 0.70) plus the 0.30 white
  // specular highlight stays just under 1, so a surface facing the headlight does not saturate.
  return TransferFunction({{lo, {0.70f, 0.68f, 0.64f, 0.0f}},
                           {lo + 0.5 * (hi - lo), {0.80f, 0.78f, 0.75f, 0.5f * max_opacity}},
                           {hi, {0.90f, 0.90f, 0.90f, max_opacity}}},
                          std::move(name));
}

std::vector<std::string> percentile_preset_names() { return {"mr-default", "mr-mip", "gray", "gray-mip"}; }

std::optional<TransferFunction> make_percentile_preset(std::string_view name, const Volume& volume) {
  if (name != "mr-default" && name != "gray" && name != "mr-mip" && name != "gray-mip") return std::nullopt;
  const ValueStats s = value_stats(volume);
  if (name == "mr-mip" || name == "gray-mip") {
    // MIP: a ray's maximum runs high, so the window reaches 10 % beyond the 99.99th percentile
    // of the foreground (bone keeps its detail instead of saturating; 8-bit data clipped at 255
    // stays under white) and starts at the split.
    const double top = std::max(s.fg_p9999, s.split + 1e-6 * (s.max - s.min + 1));
    const double hi = top + 0.1 * (top - s.split);
    return TransferFunction({{s.split, {0, 0, 0, 0}}, {hi, {1, 1, 1, 1}}}, std::string(name));
  }
  // Composite: opacity ramps from the split (the isovalue of the iso modes) to the 99.5th
  // percentile of the foreground.
  const double lo = std::max(s.split, std::min(s.fg_p01, s.fg_p50));
  return make_ramp_preset(lo, std::max(s.fg_p995, lo + 1e-6 * (s.max - s.min + 1)), 0.30f, std::string(name));
}

}  // namespace dasray
