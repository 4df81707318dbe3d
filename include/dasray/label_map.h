#pragma once
// Label maps (segmentations, e.g. an AI model's output): an integer volume with one label per
// voxel, a colour/opacity table for the labels, and what the renderer and the slices need from
// them: labels sampled by world position (nearest) and smooth per-label surfaces.
//
// Label 0 is the background and is never drawn. A label map may lie on the scan's grid or on any
// other grid in the same patient space (LPS mm): it is sampled by world position, nearest voxel.
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "dasray/image.h"
#include "dasray/reslice.h"
#include "dasray/transfer_function.h"
#include "dasray/volume.h"

namespace dasray {

struct LabelStyle {
  int label = 0;
  std::string name;
  float r = 1, g = 1, b = 1;  // 0..1
  float opacity = 1;          // 0..1: 1 draws an opaque surface, less a translucent shell
  bool visible = true;
};

// ITK-SNAP's default label colours for 1..6 (red, green, blue, yellow, cyan, magenta), then
// hues spaced by the golden angle; opaque and visible. Label 0: transparent, hidden.
LabelStyle default_label_style(int label);

// Styles by label value; a label the table does not list gets default_label_style().
class LabelColors {
 public:
  void set(const LabelStyle& style) { entries_[style.label] = style; }
  LabelStyle style(int label) const;
  const std::map<int, LabelStyle>& entries() const { return entries_; }

 private:
  std::map<int, LabelStyle> entries_;
};

// A key that changes whenever the styles change (visibility, opacity, colour): what a cached
// label scene is kept under (serve's 3D view, the Python module).
std::string label_style_key(const LabelColors& colors);

// Reads a label colour table, telling the two formats apart line by line:
//  - ITK-SNAP label description: `IDX R G B A VIS MSH "LABEL"` (R, G, B 0..255, A 0..1,
//    VIS 0/1), `#` comments;
//  - 3D Slicer colour table (.ctbl / .txt): `IDX NAME R G B A` (all 0..255), `#` comments.
// Label 0 is always the background. Throws io when the file cannot be read and format with
// one line naming the file, the line number, the field and what was expected.
LabelColors read_label_colors(const std::filesystem::path& path);
LabelColors parse_label_colors(std::string_view text, const std::string& source_name);

// Label values must be integers in 0..65535: throws format (naming `what`) for a fractional
// or negative value (float32 label files are accepted when they hold integers).
void check_label_values(const Volume& labels, const std::string& what);

// The label of the voxel of `labels` nearest to world point p (LPS mm); 0 outside its box
// (the voxel centres' hull plus half a voxel).
int label_at_world(const Volume& labels, Vec3 p_world);

// `labels` on `target`'s grid: each target voxel takes label_at_world at its centre. A uint16
// volume with target's dims, spacing, origin and direction. When the grids coincide the labels
// are copied as they are.
Volume labels_on_grid(const Volume& labels, const Volume& target);

struct LabelSurfaceParams {
  // Gaussian sigma, in voxels of the grid, of the indicator each surface is the 0.5 level of:
  // about one voxel rounds the staircase of the raw labels off without moving a flat face.
  double smoothing_voxels = 1.0;
};

// One label's surface: the smoothed indicator of (label == L), 0..255, on the voxels
// [lo, lo + dims) of the grid (its bounding box padded by the smoothing's reach; outside it the
// indicator is 0). The surface is where the trilinear indicator crosses 127.5.
struct LabelSurface {
  LabelStyle style;
  std::int64_t lo[3] = {0, 0, 0};
  Volume indicator;  // uint8, dims of the padded box
  std::int64_t voxels = 0;  // voxels carrying the label
};

// The surfaces the renderer draws, for labels on a scan's grid (labels_on_grid first when the
// label map has its own). Labels that are hidden or have opacity 0 get no surface.
// Throws argument for a bad smoothing and unsupported beyond kMaxSurfaces visible labels.
class LabelScene {
 public:
  static constexpr int kMaxSurfaces = 256;
  LabelScene() = default;
  LabelScene(const Volume& labels_on_scan_grid, const LabelColors& colors, const LabelSurfaceParams& params = {});
  Dims dims() const { return dims_; }
  const std::vector<LabelSurface>& surfaces() const { return surfaces_; }
  bool empty() const { return surfaces_.empty(); }

 private:
  Dims dims_{};
  std::vector<LabelSurface> surfaces_;
};

// A transfer function that shows nothing: render labels alone with it.
TransferFunction transparent_transfer_function();

// A slice's grey image with the labels over it (RGB): inside a label, the grey blended with the
// label's colour at `fill_opacity` times its own opacity; on its outline (a labelled pixel with a
// 4-neighbour of another label) the colour itself. Pixel (c, r) samples `labels` at the world
// position the slice puts it at (nearest), so the label map may have its own grid.
Image8 overlay_labels(const Image8& grey, const SliceImage& slice, const Volume& labels, const LabelColors& colors,
                      double fill_opacity = 0.4);

}  // namespace dasray
