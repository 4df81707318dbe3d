#pragma once
// --preset NAME with --presets-file FILE: the Slicer-style presets (built-in clinical set or a
// user's presets.xml) beside dasray's own transfer-function presets (make_preset).
#include <optional>
#include <string>

#include "dasray/render.h"
#include "dasray/volume_property.h"

namespace dasray::cli {

// The VolumeProperty `preset` names: in `presets_file` when one is given (where it must be),
// else in the built-in clinical set; nullopt when it is none of those (one of make_preset's
// names, or empty). Repairs the file needed are printed to stderr. Throws as find_preset does.
std::optional<VolumeProperty> find_volume_property(const std::string& preset, const std::string& presets_file);

// The preset's shading, interpolation and blend mode into `params`, except what the user set:
// `mode_given` / `filter_given` keep --mode / --filter, `no_shading` keeps shading off.
void apply_volume_property(const VolumeProperty& property, bool mode_given, bool filter_given, bool no_shading,
                           RenderParams* params);

}  // namespace dasray::cli
