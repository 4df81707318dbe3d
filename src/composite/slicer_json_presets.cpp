// Slicer's JSON volume-property files (volume-property-schema-v1.0.0.json): the same presets
// as presets.xml, as objects. Only the first component is read (scalar volumes).
#include <nlohmann/json.hpp>

#include "dasray/error.h"
#include "dasray/volume_property.h"
#include "volume_property_build.h"

namespace dasray {
namespace {

using nlohmann::json;

struct JsonReader {
  std::string preset;
  std::vector<std::string>* warnings;

  [[noreturn]] void fail(const char* attribute, const std::string& why) const {
    throw Error(ErrorKind::format, "preset '" + preset + "' attribute " + attribute + ": " + why);
  }
  double number(const json& j, const char* attribute, const char* key) const {
    if (!j.contains(key) || !j[key].is_number()) fail(attribute, std::string("expected a number '") + key + "'");
    return j[key].get<double>();
  }
  // {"points": [{"x":, "y" | "color": [r,g,b], "midpoint":, "sharpness":}, ...]} -> flat nodes.
  std::vector<double> nodes(const json& component, const char* attribute, bool color, bool required) const {
    if (!component.contains(attribute)) {
      if (required) fail(attribute, "missing");
      return {};
    }
    const json& f = component[attribute];
    if (!f.is_object() || !f.contains("points") || !f["points"].is_array()) fail(attribute, "expected {\"points\": [...]}");
    if (required && f["points"].empty()) fail(attribute, "has no points");
    std::vector<double> out;
    bool curved = false;
    for (const json& q : f["points"]) {
      if (!q.is_object()) fail(attribute, "a point is not an object");
      out.push_back(number(q, attribute, "x"));
      if (color) {
        if (!q.contains("color") || !q["color"].is_array() || q["color"].size() != 3)
          fail(attribute, "expected \"color\": [r, g, b]");
        for (const json& c : q["color"]) {
          if (!c.is_number()) fail(attribute, "colour components must be numbers");
          out.push_back(c.get<double>());
        }
      } else {
        out.push_back(number(q, attribute, "y"));
      }
      curved = curved || (q.contains("midpoint") && q["midpoint"].is_number() && q["midpoint"].get<double>() != 0.5) ||
               (q.contains("sharpness") && q["sharpness"].is_number() && q["sharpness"].get<double>() != 0.0);
    }
    if (curved)
      warnings->push_back("preset '" + preset + "' attribute " + attribute +
                          ": midpoint/sharpness other than 0.5/0 read as linear between points");
    if (raise_repeated_x(&out, color ? 4 : 2))
      warnings->push_back("preset '" + preset + "' attribute " + attribute +
                          ": repeated or decreasing x raised just above the previous one (as Slicer does)");
    return out;
  }
};

VolumeProperty read_json_property(const json& j, const JsonReader& r) {
  if (!j.is_object()) r.fail("volumeProperties", "an entry is not an object");
  if (!j.contains("components") || !j["components"].is_array() || j["components"].empty())
    r.fail("components", "expected a non-empty array");
  if (j["components"].size() > 1)
    r.warnings->push_back("preset '" + r.preset + "': only the first of " + std::to_string(j["components"].size()) +
                          " components is read");
  const json& c = j["components"][0];
  if (!c.is_object()) r.fail("components", "the first component is not an object");
  VolumeProperty p;
  p.name = r.preset;
  std::vector<double> gradient = r.nodes(c, "gradientOpacity", false, false);
  if (c.value("disableGradientOpacity", false)) gradient.clear();
  set_transfer_functions(&p, {r.nodes(c, "scalarOpacity", false, true), r.nodes(c, "rgbTransferFunction", true, true), gradient},
                         [&](const char* attribute, const std::string& why) { r.fail(attribute, why); });
  if (c.contains("shade")) {
    if (!c["shade"].is_boolean()) r.fail("shade", "expected true or false");
    p.shading.enabled = c["shade"].get<bool>();
  }
  if (c.contains("lighting")) {
    const json& l = c["lighting"];
    if (!l.is_object()) r.fail("lighting", "expected an object");
    const auto unit = [&](const char* key) {
      const double v = r.number(l, "lighting", key);
      if (!(v >= 0 && v <= 1)) r.fail("lighting", std::string(key) + " " + std::to_string(v) + " is outside [0, 1]");
      return static_cast<float>(v);
    };
    p.shading.ambient = unit("ambient");
    p.shading.diffuse = unit("diffuse");
    p.shading.specular = unit("specular");
    const double power = r.number(l, "lighting", "specularPower");
    if (!(power >= 0 && power <= 128)) r.fail("lighting", "specularPower " + std::to_string(power) + " is outside [0, 128]");
    p.shading.shininess = static_cast<float>(power);
  }
  const std::string interpolation = j.value("interpolationType", std::string("linear"));
  if (interpolation == "nearest") p.interpolation = Filter::nearest;
  else if (interpolation == "cubic")
    r.warnings->push_back("preset '" + r.preset + "': cubic interpolation read as trilinear");
  else if (interpolation != "linear") r.fail("interpolationType", "'" + interpolation + "': expected nearest, linear or cubic");
  if (j.contains("effectiveRange")) {
    const json& e = j["effectiveRange"];
    if (!e.is_array() || e.size() != 2 || !e[0].is_number() || !e[1].is_number())
      r.fail("effectiveRange", "expected [min, max]");
    if (e[1].get<double>() >= e[0].get<double>()) p.effective_range = std::pair{e[0].get<double>(), e[1].get<double>()};
  }
  set_blend_mode(&p);
  return p;
}

}  // namespace

PresetFile parse_slicer_volume_property_json(std::string_view text, const std::string& source, const std::string& name) {
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::exception& e) {
    throw Error(ErrorKind::format, source + ": not valid JSON (" + e.what() + ")");
  }
  if (!doc.is_object() || !doc.contains("volumeProperties") || !doc["volumeProperties"].is_array() ||
      doc["volumeProperties"].empty())
    throw Error(ErrorKind::format, source + ": expected an object with a non-empty 'volumeProperties' array");
  PresetFile file;
  const json& list = doc["volumeProperties"];
  for (std::size_t i = 0; i < list.size(); ++i) {
    std::string preset = list[i].is_object() && list[i].contains("name") && list[i]["name"].is_string()
                             ? list[i]["name"].get<std::string>()
                             : (list.size() == 1 ? name : name + "#" + std::to_string(i));
    const JsonReader reader{preset, &file.warnings};
    try {
      file.presets.push_back(read_json_property(list[i], reader));
    } catch (const Error& error) {
      file.rejected.emplace_back(preset, source + ": " + error.what());
    }
  }
  return file;
}

}  // namespace dasray
