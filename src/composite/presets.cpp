// Built-in transfer functions. CT presets are in Hounsfield units, following the usual
// radiology ranges (air < -900, lung -900..-500, fat -100, soft tissue 20..80, contrast-filled
// vessels 150..500, bone 300..2000); `gray`, `gray-mip`, `mr-default` and `mr-mip` adapt to the
// volume's foreground percentiles (percentile_presets.cpp).
#include "dasray/error.h"
#include "dasray/first_picture.h"
#include "dasray/transfer_function.h"

namespace dasray {

std::vector<std::string> preset_names() {
  std::vector<std::string> names = {"ct-bone", "ct-soft", "ct-angio", "ct-lung"};
  for (const std::string& n : percentile_preset_names()) names.push_back(n);
  return names;
}

TransferFunction make_preset(std::string_view name, const Volume& volume) {
  if (auto percentile = make_percentile_preset(name, volume)) return *percentile;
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
  std::string valid;
  for (const auto& n : preset_names()) valid += (valid.empty() ? "" : ", ") + n;
  throw Error(ErrorKind::argument, "unknown preset '" + std::string(name) + "', expected one of: " + valid);
}

}  // namespace dasray
