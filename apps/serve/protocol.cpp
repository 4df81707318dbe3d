#include "protocol.h"

#include <algorithm>
#include <cmath>

#include "dasray/das_rule.h"
#include "dasray/distance_function.h"
#include "dasray/error.h"
#include "dasray/names.h"
#include "dasray/orientation.h"
#include "dasray/volume_property.h"
#include "json_fields.h"
#include "slice_protocol.h"

namespace dasray::serve {
namespace {

using nlohmann::json;

// The canvas's sides, clamped to [kMinSide, kMaxSide]. An oversized canvas (a 1-up view at
// devicePixelRatio 2 asks for 2560x1600) is scaled down whole, keeping its aspect: the page
// stretches the frame over its canvas, so clamping one side alone would distort the picture.
void parse_canvas(const json& j, ViewRequest* v) {
  double w = number(j, "width", v->width, -1e308, 1e308), h = number(j, "height", v->height, -1e308, 1e308);
  const double longest = std::max(w, h);
  if (longest > kMaxSide) {
    w *= kMaxSide / longest;
    h *= kMaxSide / longest;
  }
  const auto clamp_side = [](double x) { return static_cast<int>(std::clamp(std::round(x), double(kMinSide), double(kMaxSide))); };
  v->width = clamp_side(w);
  v->height = clamp_side(h);
}

CameraParams parse_camera(const json& j) {
  CameraParams c;
  if (!j.contains("camera") || j["camera"].is_null()) return c;
  const json& cam = j["camera"];
  if (!cam.is_object()) bad("'camera': expected an object");
  c.azimuth_deg = number(cam, "azimuth", 0, -1e6, 1e6);
  c.elevation_deg = number(cam, "elevation", 0, -90, 90);
  c.zoom = number(cam, "zoom", 1, kMinZoom, kMaxZoom);
  c.orthographic = boolean(cam, "ortho", false);
  if (cam.contains("pan") && !cam["pan"].is_null()) {
    const std::vector<double> pan = numbers(cam, "pan", 2);
    c.pan_x = std::clamp(pan[0], -10.0, 10.0);
    c.pan_y = std::clamp(pan[1], -10.0, 10.0);
  }
  return c;
}

std::optional<Vec3> parse_orbit_centre(const json& j) {
  if (!j.contains("camera") || !j["camera"].is_object()) return std::nullopt;
  const json& cam = j["camera"];
  if (!cam.contains("centre") || cam["centre"].is_null()) return std::nullopt;
  const std::vector<double> c = numbers(cam, "centre", 3);
  for (double x : c)
    if (std::abs(x) > 1e6) bad("'centre': expected world coordinates within 1e6 mm");
  return Vec3{c[0], c[1], c[2]};
}

std::optional<std::vector<GradientOpacityPoint>> parse_gradient_opacity(const json& j) {
  if (!j.contains("gradient_opacity") || j["gradient_opacity"].is_null()) return std::nullopt;
  const json& a = j["gradient_opacity"];
  if (!a.is_array() || a.size() > kMaxTfPoints)
    bad("'gradient_opacity': expected an array of at most " + std::to_string(kMaxTfPoints) + " [magnitude, opacity] points");
  std::vector<GradientOpacityPoint> points;
  for (const json& p : a) {
    if (!p.is_array() || p.size() != 2 || !p[0].is_number() || !p[1].is_number())
      bad("'gradient_opacity': each point is [magnitude, opacity]");
    const double m = p[0].get<double>(), o = p[1].get<double>();
    if (!std::isfinite(m) || m < 0 || m > 1e9) bad("'gradient_opacity': magnitudes must be finite and >= 0");
    if (!(o >= 0 && o <= 1)) bad("'gradient_opacity': opacities must be in [0, 1]");
    points.push_back({m, float(o)});
  }
  std::stable_sort(points.begin(), points.end(),
                   [](const GradientOpacityPoint& a, const GradientOpacityPoint& b) { return a.magnitude < b.magnitude; });
  return points;
}

const VolumeProperty* clinical_preset(const std::string& name) {
  for (const VolumeProperty& p : clinical_presets().presets)
    if (p.name == name) return &p;
  return nullptr;
}

std::vector<TfPoint> parse_tf(const json& j) {
  std::vector<TfPoint> points;
  if (!j.contains("tf") || j["tf"].is_null()) return points;
  const json& a = j["tf"];
  if (!a.is_array() || a.size() > kMaxTfPoints)
    bad("'tf': expected an array of at most " + std::to_string(kMaxTfPoints) + " [value, r, g, b, opacity] points");
  for (const json& p : a) {
    if (!p.is_array() || p.size() != 5) bad("'tf': each point is [value, r, g, b, opacity]");
    double v[5];
    for (int i = 0; i < 5; ++i) {
      if (!p[i].is_number() || !std::isfinite(p[i].get<double>())) bad("'tf': expected finite numbers");
      v[i] = p[i].get<double>();
      if (i > 0 && (v[i] < 0 || v[i] > 1)) bad("'tf': colour and opacity must be in [0, 1]");
    }
    points.push_back({v[0], {float(v[1]), float(v[2]), float(v[3]), float(v[4])}});
  }
  std::stable_sort(points.begin(), points.end(), [](const TfPoint& a, const TfPoint& b) { return a.value < b.value; });
  return points;
}

ViewRequest parse_view(const json& j, const ViewRequest& defaults) {
  ViewRequest v = defaults;
  v.seq = static_cast<std::int64_t>(number(j, "seq", 0, 0, 9e15));
  v.moving = boolean(j, "moving", false);
  parse_canvas(j, &v);
  v.camera = parse_camera(j);
  v.orbit_centre = parse_orbit_centre(j);
  v.mode = text(j, "mode", v.mode);
  parse_render_mode(v.mode, "unknown mode");
  v.preset = text(j, "preset", "");
  if (!v.preset.empty()) {
    std::vector<std::string> presets = preset_names();
    presets.push_back("window");
    for (const VolumeProperty& p : clinical_presets().presets) presets.push_back(p.name);
    one_of(v.preset, presets, "preset");
  }
  v.window = optional_number(j, "window", 1e-3, 1e6);
  v.level = optional_number(j, "level", -1e6, 1e6);
  v.tf = parse_tf(j);
  v.gradient_opacity = parse_gradient_opacity(j);
  v.isovalue = optional_number(j, "iso", -1e9, 1e9);
  v.d1 = static_cast<float>(number(j, "d1", v.d1, kMinDasStep, kMaxDasStep));
  v.d2 = static_cast<float>(number(j, "d2", v.d2, kMinDasStep, kMaxDasStep));
  if (v.d2 < v.d1) bad("'d2' must be at least 'd1'");
  v.step = number(j, "step", v.step, kMinStep, kMaxStep);
  v.distance = text(j, "distance", v.distance);
  parse_distance_function(v.distance);
  v.preintegrate = boolean(j, "preintegrate", v.preintegrate);
  v.das_rule = text(j, "das_rule", v.das_rule);
  parse_das_rule(v.das_rule, "'das_rule'");
  v.das_tolerance = number(j, "das_tolerance", v.das_tolerance, kMinDasTolerance, kMaxDasTolerance);
  v.filter = j.contains("filter") && j["filter"].is_null() ? std::string() : text(j, "filter", v.filter);
  if (!v.filter.empty()) parse_filter(v.filter, "'filter'");
  if (j.contains("crop") && !j["crop"].is_null()) {
    const std::vector<double> c = numbers(j, "crop", 6);
    v.crop = CropBox{c[0], c[1], c[2], c[3], c[4], c[5]};
    if (c[0] > c[1] || c[2] > c[3] || c[4] > c[5]) bad("'crop': expected x0 <= x1, y0 <= y1, z0 <= z1");
  }
  if (j.contains("clip") && !j["clip"].is_null()) {
    const std::vector<double> c = numbers(j, "clip", 4);
    if (c[0] == 0 && c[1] == 0 && c[2] == 0) bad("'clip': the normal must not be zero");
    v.clip = ClipPlane{{c[0], c[1], c[2]}, c[3]};
  }
  v.labels = parse_label_view(j);
  return v;
}

}  // namespace

ClientMessage parse_client_message(const std::string& message, const ViewRequest& defaults) {
  if (message.size() > kMaxMessageBytes) bad("message of " + std::to_string(message.size()) + " bytes: too long");
  const json j = json::parse(message, nullptr, false);
  if (j.is_discarded()) bad("malformed JSON");
  if (!j.is_object()) bad("expected a JSON object");
  ClientMessage m;
  m.type = text(j, "type", "");
  if (m.type == "view") {
    m.view = parse_view(j, defaults);
  } else if (m.type == "pick") {
    m.view = parse_view(j, defaults);
    if (!j.contains("x") || !j.contains("y") || j["x"].is_null() || j["y"].is_null())
      bad("'x' and 'y': a pick needs the pixel");
    m.pick.x = static_cast<int>(number(j, "x", -1, 0, m.view.width - 1));
    m.pick.y = static_cast<int>(number(j, "y", -1, 0, m.view.height - 1));
  } else if (m.type == "open") {
    m.open.path = text(j, "path", "");
    if (m.open.path.empty()) bad("'open' needs a 'path'");
    m.open.labels = boolean(j, "labels", false);
  } else if (m.type == "slice" || m.type == "roi") {
    m.slice = parse_slice_request(j, m.type == "roi");
  } else if (m.type == "orient") {
    m.orient.code = text(j, "code", "");
    if (!m.orient.code.empty()) direction_from_code(m.orient.code);  // throws naming the code
    if (j.contains("flips") && !j["flips"].is_null()) {
      if (!j["flips"].is_array() || j["flips"].size() > 3) bad("'flips': expected at most 3 of \"x\", \"y\", \"z\"");
      for (const json& f : j["flips"]) {
        if (!f.is_string()) bad("'flips': expected \"x\", \"y\" or \"z\"");
        parse_axis(f.get<std::string>());
        m.orient.flips.push_back(f.get<std::string>());
      }
    }
  } else {
    bad("unknown message type '" + m.type + "': expected view, open, slice, roi, orient or pick");
  }
  return m;
}

RenderParams render_params_for(const ViewRequest& view) {
  RenderParams p;
  p.width = view.width;
  p.height = view.height;
  p.camera = view.camera;
  p.mode = parse_render_mode(view.mode);
  p.das.d1 = view.d1;
  p.das.d2 = view.d2;
  p.step_voxels = view.step;
  p.distance.fn = parse_distance_function(view.distance);
  p.preintegrate = view.preintegrate;
  p.das.rule = parse_das_rule(view.das_rule);
  p.das.tolerance = static_cast<float>(view.das_tolerance);
  if (view.isovalue) p.isovalue = *view.isovalue;
  p.crop = view.crop;
  p.clip = view.clip;
  if (const VolumeProperty* clinical = view.tf.empty() ? clinical_preset(view.preset) : nullptr) {
    p.shading = clinical->shading;
    p.filter = clinical->interpolation;
  }
  if (!view.filter.empty()) p.filter = parse_filter(view.filter);
  return p;
}

RenderParams render_params_for(const ViewRequest& view, const Volume& volume) {
  RenderParams p = render_params_for(view);
  if (view.orbit_centre) {
    p.camera.fit_center_mm = *view.orbit_centre;
    p.camera.fit_radius_mm = world_radius(volume);
  }
  return p;
}

bool is_clinical_preset(const std::string& name) { return clinical_preset(name) != nullptr; }

TransferFunction remap_to_window(const TransferFunction& tf, double level, double window) {
  const double lo = tf.value_lo(), hi = tf.value_hi();
  const double scale = hi > lo ? window / (hi - lo) : 1.0;
  std::vector<TfPoint> points = tf.points();
  for (TfPoint& p : points) p.value = level - window / 2 + (p.value - lo) * scale;
  return TransferFunction(std::move(points), tf.name());
}

namespace {

TransferFunction base_transfer_function(const ViewRequest& view, const Volume& volume,
                                        const std::string& default_preset) {
  if (!view.tf.empty()) return TransferFunction(view.tf, "custom");
  const std::string name = view.preset.empty() ? default_preset : view.preset;
  if (name == "window") {
    const double w = view.window.value_or(volume.value_max() - volume.value_min() + 1);
    return make_window(view.level.value_or((volume.value_max() + volume.value_min()) / 2), w);
  }
  const VolumeProperty* clinical = clinical_preset(name);
  const TransferFunction tf = clinical ? clinical->tf : make_preset(name, volume);
  if (!view.window && !view.level) return tf;
  TransferFunction remapped = remap_to_window(tf, view.level.value_or((tf.value_lo() + tf.value_hi()) / 2),
                                              view.window.value_or(tf.value_hi() - tf.value_lo()));
  remapped.set_gradient_opacity(tf.gradient_opacity());
  return remapped;
}

}  // namespace

TransferFunction transfer_function_for(const ViewRequest& view, const Volume& volume,
                                       const std::string& default_preset) {
  TransferFunction tf = base_transfer_function(view, volume, default_preset);
  if (view.gradient_opacity) tf.set_gradient_opacity(*view.gradient_opacity);
  return tf;
}

nlohmann::json protocol_info(const ViewRequest& d) {
  json views = json::array();
  for (const ViewPreset& v : kViewPresets)
    views.push_back({{"name", v.name}, {"azimuth", v.azimuth_deg}, {"elevation", v.elevation_deg}});
  return {{"defaults",
           {{"mode", d.mode},
            {"d1", d.d1},
            {"d2", d.d2},
            {"step", d.step},
            {"distance", d.distance},
            {"preintegrate", d.preintegrate},
            {"das_rule", d.das_rule},
            {"das_tolerance", d.das_tolerance},
            {"width", d.width},
            {"height", d.height}}},
          {"limits",
           {{"min_side", kMinSide},
            {"max_side", kMaxSide},
            {"max_tf_points", kMaxTfPoints},
            {"max_message_bytes", kMaxMessageBytes},
            {"d_min", kMinDasStep},
            {"d_max", kMaxDasStep},
            {"step_min", kMinStep},
            {"step_max", kMaxStep},
            {"zoom_min", kMinZoom},
            {"zoom_max", kMaxZoom},
            {"das_tolerance_min", kMinDasTolerance},
            {"das_tolerance_max", kMaxDasTolerance}}},
          {"modes", render_mode_names()},
          {"distances", distance_function_names()},
          {"das_rules", {"paper", "bounded"}},
          {"filters", filter_names()},
          {"views", views},
          {"max_side", kMaxSide}};
}

nlohmann::json frame_header(const FrameInfo& f) {
  const RenderStats& s = f.stats;
  return {{"type", "frame"},
          {"seq", f.seq},
          {"moving", f.moving},
          {"width", f.width},
          {"height", f.height},
          {"canvas_width", f.canvas_width},
          {"canvas_height", f.canvas_height},
          {"format", f.format},
          {"scan_id", f.scan_id},
          {"stats",
           {{"rays", s.rays},
            {"samples_per_ray", s.samples_per_ray()},
            {"isovalue", s.isovalue},
            {"threads", s.threads},
            {"preprocess_ms", s.times.preprocess_ms},
            {"sampling_ms", s.times.sampling_ms},
            {"drawing_ms", s.times.drawing_ms},
            {"render_ms", s.times.total_ms},
            {"encode_ms", f.encode_ms},
            {"queue_ms", f.queue_ms}}}};
}

std::string pack_frame(const nlohmann::json& header, const std::vector<std::uint8_t>& image) {
  const std::string h = header.dump();
  std::string out;
  out.reserve(4 + h.size() + image.size());
  const std::uint32_t n = static_cast<std::uint32_t>(h.size());
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((n >> (8 * i)) & 0xff));
  out += h;
  out.append(reinterpret_cast<const char*>(image.data()), image.size());
  return out;
}

std::string error_message(std::int64_t seq, const std::string& message) {
  return nlohmann::json{{"type", "error"}, {"seq", seq}, {"message", message}}.dump();
}

}  // namespace dasray::serve
