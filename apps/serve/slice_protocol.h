#pragma once
// The slice panes' messages (MPR, include/dasray/reslice.h), parsed and checked like the view
// message (protocol.h):
//   {"type":"slice", "seq":N, "plane":"axial"|"coronal"|"sagittal", "position":mm|null,
//    "window":W|null, "level":L|null, "slab":mm, "slab_mode":"mip"|"minip"|"mean",
//    "filter":"trilinear"|"nearest", "labels":{...}|null, "encoding":"png"|"raw"}
//   {"type":"roi", ...the slice fields..., "centre":[x,y,z], "radius":mm}
// "position" is the world coordinate the plane sits at (S for axial, P for coronal, L for
// sagittal, LPS mm, as `dasray slice --position`); null: the volume's centre. "raw" sends the
// 8-bit pixels as they are (grey, or RGB with labels): no encoding or decoding on either side,
// for a page on the same machine; "png" (the default) is 3-5x smaller for a remote one. null window/level:
// the scan's slice window (default_slice_window). "labels" (also in a view message):
//   {"show":bool, "opacity":fill 0..1, "styles":[{"label":K, "color":[r,g,b], "opacity":a,
//    "visible":bool}, ...]}: overrides of the label table the server was started with.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "dasray/label_map.h"
#include "dasray/reslice.h"

namespace dasray::serve {

inline constexpr double kMaxSlabMm = 1000;
inline constexpr double kMaxPositionMm = 1e6;
inline constexpr std::size_t kMaxLabelStyles = 256;

// What the page changes of one label's style; what it leaves out stays as the table has it.
struct LabelOverride {
  int label = 1;
  std::optional<std::array<float, 3>> color;
  std::optional<float> opacity;
  std::optional<bool> visible;
};

struct LabelView {
  bool show = true;
  double fill_opacity = 0.4;  // slices: the fill (outlines are opaque), as `dasray slice`
  std::vector<LabelOverride> styles;
};

struct SliceRequest {
  std::int64_t seq = 0;
  std::string plane = "axial";
  std::optional<double> position_mm;
  std::optional<double> window, level;
  double slab_mm = 0;
  std::string slab_mode = "mip";
  std::string filter = "trilinear";
  std::string encoding = "png";
  LabelView labels;
  Vec3 roi_centre_mm;  // "roi" only
  double roi_radius_mm = 0;
};

// The "slice" or "roi" message's fields (`with_roi`: centre and radius are required).
SliceRequest parse_slice_request(const nlohmann::json& j, bool with_roi);
// The "labels" field, or the defaults when it is absent or null.
LabelView parse_label_view(const nlohmann::json& j);

// The plane the request names on `volume` (its centre when no position is given).
SlicePlane slice_plane_for(const SliceRequest& request, const Volume& volume);
ResliceParams reslice_params_for(const SliceRequest& request);
// The file's table with the page's overrides applied.
LabelColors label_colors_for(const LabelColors& table, const LabelView& view);

}  // namespace dasray::serve
