#include "clinical_choice.h"

#include <cstdio>

#include "dasray/error.h"

namespace dasray::cli {

std::optional<VolumeProperty> find_volume_property(const std::string& preset, const std::string& presets_file) {
  if (!presets_file.empty()) {
    const PresetFile file = read_slicer_presets(presets_file);
    for (const std::string& w : file.warnings) std::fprintf(stderr, "dasray: warning: %s: %s\n", presets_file.c_str(), w.c_str());
    if (preset.empty()) throw Error(ErrorKind::argument, "--presets-file needs --preset NAME ('dasray presets --presets-file FILE' lists them)");
    return find_preset(file, preset, presets_file);
  }
  for (const VolumeProperty& p : clinical_presets().presets)
    if (p.name == preset) return p;
  return std::nullopt;
}

void apply_volume_property(const VolumeProperty& property, bool mode_given, bool filter_given, bool no_shading,
                           RenderParams* params) {
  if (!mode_given) params->mode = property.mode;
  if (!filter_given) params->filter = property.interpolation;
  params->shading = property.shading;
  if (no_shading) params->shading.enabled = false;
}

}  // namespace dasray::cli
