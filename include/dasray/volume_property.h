#pragma once
// Volume properties as 3D Slicer keeps them (MRML VolumeProperty): colour and scalar-opacity
// transfer functions, a gradient-magnitude opacity, shading, interpolation and blend mode.
// Read from Slicer's presets.xml, or taken from dasray's built-in clinical set (Slicer's
// numbers; docs/PRESETS.md).
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "dasray/render.h"
#include "dasray/transfer_function.h"

namespace dasray {

struct VolumeProperty {
  std::string name;
  // Colour and scalar opacity merged on the union of their nodes (both piecewise linear, so
  // the merge is exact). Slicer's opacities are taken as dasray's: per voxel of the smallest
  // spacing (docs/PRESETS.md, "Opacity units").
  // Its gradientOpacity is the TF's gradient_opacity() (magnitude in value per mm).
  TransferFunction tf;
  Shading shading;
  Filter interpolation = Filter::trilinear;
  RenderMode mode = RenderMode::fixed;  // the blend mode: a MIP preset renders as MIP
  std::optional<std::pair<double, double>> effective_range;  // Slicer's "0 -1" = unset
};

// A presets file: the presets it holds, the ones refused (name, one-line reason naming the
// attribute) and the repairs applied (Slicer's own: see read_slicer_presets).
struct PresetFile {
  std::vector<VolumeProperty> presets;
  std::vector<std::pair<std::string, std::string>> rejected;
  std::vector<std::string> warnings;
};

// Parses the text of a Slicer presets.xml (<MRML><VolumeProperty .../> ...).
// Counted lists "N v1 v2 ..." are read as Slicer does: x values that repeat or go down are
// raised to the next representable double above the previous one (Slicer's HigherAndUnique);
// a number with trailing junk such as "-250.0.0" is read as its longest numeric prefix, as
// Slicer's atof does, with a warning. A count that is not a multiple of the node size (2 for
// opacities, 4 for colours), a count that disagrees with the numbers present, a token that is
// not a number at all, or a missing colour/opacity refuses that preset with a one-line reason
// ("preset 'X' attribute scalarOpacity: ..."); the other presets still load. A preset named
// "...MIP" renders as MIP (Slicer's file carries no blend mode). Throws format only when the
// text is not XML or has no VolumeProperty element; `source` names it in messages.
PresetFile parse_slicer_presets(std::string_view xml, const std::string& source);
// Slicer's JSON volume-property file ({"@schema": ..., "volumeProperties": [{...}]}): the
// first component's scalarOpacity, rgbTransferFunction, gradientOpacity (unless
// disableGradientOpacity), shade, lighting, interpolationType and effectiveRange, with the same
// repairs and refusals; midpoint/sharpness other than linear are read as linear (a warning).
// A property without a "name" is called `name` (with "#i" when the file holds several).
PresetFile parse_slicer_volume_property_json(std::string_view text, const std::string& source, const std::string& name);
// Reads and parses a file: JSON when it ends in .json (named after the file's stem), else
// presets.xml. Throws io when it cannot be read.
PresetFile read_slicer_presets(const std::filesystem::path& path);

// dasray's built-in clinical set: Slicer's CT and MR presets (parsed from the copy of
// Slicer's presets.xml compiled in), plus "X-ray" (an average intensity projection).
const PresetFile& clinical_presets();

// The preset called `name` (exact match) in `file`; throws argument naming the valid ones, or
// format with the reason when the preset was refused.
const VolumeProperty& find_preset(const PresetFile& file, std::string_view name, const std::string& source);

}  // namespace dasray
