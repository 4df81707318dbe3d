#include "slice_protocol.h"

#include <cmath>
#include <cstdio>

#include "dasray/names.h"
#include "json_fields.h"

namespace dasray::serve {

using nlohmann::json;

LabelView parse_label_view(const json& j) {
  LabelView v;
  if (!j.contains("labels") || j["labels"].is_null()) return v;
  const json& l = j["labels"];
  if (!l.is_object()) bad("'labels': expected an object");
  v.show = boolean(l, "show", true);
  v.fill_opacity = number(l, "opacity", v.fill_opacity, 0, 1);
  if (!l.contains("styles") || l["styles"].is_null()) return v;
  const json& styles = l["styles"];
  if (!styles.is_array() || styles.size() > kMaxLabelStyles)
    bad("'labels.styles': expected an array of at most " + std::to_string(kMaxLabelStyles) + " label styles");
  for (const json& s : styles) {
    if (!s.is_object()) bad("'labels.styles': each style is an object with 'label'");
    if (!s.contains("label")) bad("'labels.styles': each style needs a 'label'");
    const double label = number(s, "label", 0, 1, 65535);
    if (label != std::floor(label)) bad("'labels.styles': 'label' must be an integer");
    LabelOverride style;
    style.label = int(label);
    if (s.contains("color") && !s["color"].is_null()) {
      const std::vector<double> c = numbers(s, "color", 3);
      for (double x : c)
        if (x < 0 || x > 1) bad("'labels.styles': colour components must be in [0, 1]");
      style.color = std::array<float, 3>{float(c[0]), float(c[1]), float(c[2])};
    }
    if (s.contains("opacity") && !s["opacity"].is_null()) style.opacity = float(number(s, "opacity", 1, 0, 1));
    if (s.contains("visible") && !s["visible"].is_null()) style.visible = boolean(s, "visible", true);
    v.styles.push_back(style);
  }
  return v;
}

SliceRequest parse_slice_request(const json& j, bool with_roi) {
  SliceRequest r;
  r.seq = static_cast<std::int64_t>(number(j, "seq", 0, 0, 9e15));
  r.plane = text(j, "plane", r.plane);
  one_of(r.plane, {"axial", "coronal", "sagittal"}, "plane");
  r.position_mm = optional_number(j, "position", -kMaxPositionMm, kMaxPositionMm);
  r.window = optional_number(j, "window", 1e-3, 1e6);
  r.level = optional_number(j, "level", -1e6, 1e6);
  r.slab_mm = number(j, "slab", 0, 0, kMaxSlabMm);
  r.slab_mode = text(j, "slab_mode", r.slab_mode);
  parse_slab_mode(r.slab_mode, "'slab_mode'");
  r.filter = text(j, "filter", r.filter);
  if (parse_filter(r.filter, "'filter'") == Filter::cubic)
    throw Error(ErrorKind::argument, "'filter' 'cubic': slices are trilinear or nearest (cubic renders in 3D only)");
  r.encoding = text(j, "encoding", r.encoding);
  one_of(r.encoding, {"png", "raw"}, "encoding");
  r.labels = parse_label_view(j);
  if (with_roi) {
    if (!j.contains("centre") || j["centre"].is_null()) bad("'roi' needs a 'centre' [x, y, z] (mm)");
    const std::vector<double> c = numbers(j, "centre", 3);
    r.roi_centre_mm = {c[0], c[1], c[2]};
    if (!j.contains("radius")) bad("'roi' needs a 'radius' (mm)");
    r.roi_radius_mm = number(j, "radius", 0, 0, kMaxPositionMm);
  }
  return r;
}

SlicePlane slice_plane_for(const SliceRequest& r, const Volume& volume) {
  const SliceOrientation o = parse_slice_orientation(r.plane, "'plane'");
  const SlicePlane at_zero = make_plane(o, 0.0);
  return make_plane(o, r.position_mm ? *r.position_mm : plane_position_of_centre(volume, at_zero));
}

ResliceParams reslice_params_for(const SliceRequest& r) {
  ResliceParams p;
  p.filter = parse_filter(r.filter, "'filter'");
  p.slab_mm = r.slab_mm;
  p.slab_mode = parse_slab_mode(r.slab_mode, "'slab_mode'");
  return p;
}

LabelColors label_colors_for(const LabelColors& table, const LabelView& view) {
  LabelColors out = table;
  for (const LabelOverride& o : view.styles) {
    LabelStyle merged = table.style(o.label);
    if (o.color) merged.r = (*o.color)[0], merged.g = (*o.color)[1], merged.b = (*o.color)[2];
    if (o.opacity) merged.opacity = *o.opacity;
    if (o.visible) merged.visible = *o.visible;
    out.set(merged);
  }
  return out;
}

}  // namespace dasray::serve
