// Built-in transfer functions. CT presets are in Hounsfield units, following the usual
// radiology ranges (air < -900, lung -900..-500, fat -100, soft tissue 20..80, contrast-filled
// vessels 150..500, bone 300..2000); `gray` adapts to the volume's own value range.
#include "dasray/error.h"
#include "dasray/transfer_function.h"

namespace dasray {

std::vector<std::string> preset_names() { return {"ct-bone", "ct-soft", "ct-angio", "ct-lung", "gray"}; }

TransferFunction make_preset(std::string_view name, const Volume& volume) {
  if (name == "ct-bone")
    return TransferFunction({{150, {0.80f, 0.55f, 0.45f, 0.00f}},
                             {300, {0.90f, 0.75f, 0.60f, 0.06f}},
                             {700, {0.95f, 0.90f, 0.80f, 0.35f}},
                             {1500, {1.00f, 1.00f, 0.95f, 0.80f}}},
                            "ct-bone");
  if (name == "ct-soft")
    return TransferFunction({{-600, {0.70f, 0.45f, 0.35f, 0.00f}},
                             {-400, {0.85f, 0.60f, 0.50f, 0.03f}},
                             {-100, {0.90f, 0.70f, 0.60f, 0.05f}},
                             {40, {0.80f, 0.35f, 0.30f, 0.03f}},
                             {300, {0.95f, 0.90f, 0.85f, 0.40f}},
                             {1200, {1.00f, 1.00f, 1.00f, 0.80f}}},
                            "ct-soft");
  if (name == "ct-angio")
    return TransferFunction({{120, {0.60f, 0.05f, 0.05f, 0.00f}},
                             {200, {0.85f, 0.15f, 0.10f, 0.30f}},
                             {450, {1.00f, 0.60f, 0.45f, 0.60f}},
                             {1200, {1.00f, 1.00f, 0.95f, 0.80f}}},
                            "ct-angio");
  if (name == "ct-lung")
    return TransferFunction({{-950, {0.30f, 0.50f, 0.80f, 0.00f}},
                             {-850, {0.45f, 0.65f, 0.90f, 0.04f}},
                             {-600, {0.85f, 0.55f, 0.50f, 0.02f}},
                             {-450, {0.90f, 0.60f, 0.55f, 0.00f}}},
                            "ct-lung");
  if (name == "gray") {
    // Ignore the lowest 10 % of the range (air / background) and ramp to white.
    const double lo = volume.value_min(), hi = volume.value_max() > lo ? volume.value_max() : lo + 1;
    return TransferFunction({{lo + 0.10 * (hi - lo), {0, 0, 0, 0}}, {hi, {1, 1, 1, 0.25f}}}, "gray");
  }
  std::string valid;
  for (const auto& n : preset_names()) valid += (valid.empty() ? "" : ", ") + n;
  throw Error(ErrorKind::argument, "unknown preset '" + std::string(name) + "', expected one of: " + valid);
}

}  // namespace dasray
