// Slicer presets.xml (MRML VolumeProperty elements) -> VolumeProperty, with Slicer's repairs.
#include <tinyxml2.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>

#include "dasray/error.h"
#include "dasray/volume_property.h"
#include "volume_property_build.h"

namespace dasray {
namespace {

// One preset's attribute reader: every failure names the preset and the attribute.
struct AttributeReader {
  const tinyxml2::XMLElement* element;
  std::string preset;
  std::vector<std::string>* warnings;

  [[noreturn]] void fail(const char* attribute, const std::string& why) const {
    throw Error(ErrorKind::format, "preset '" + preset + "' attribute " + attribute + ": " + why);
  }

  // A number, or its longest numeric prefix (Slicer reads numbers with atof), with a warning.
  double number(const char* attribute, const std::string& token) const {
    const char* begin = token.c_str();
    char* end = nullptr;
    const double v = std::strtod(begin, &end);
    if (end == begin || !std::isfinite(v)) fail(attribute, "'" + token + "' is not a number");
    if (*end != '\0')
      warnings->push_back("preset '" + preset + "' attribute " + attribute + ": '" + token + "' read as " +
                          std::to_string(v) + " (its numeric prefix, as Slicer's atof reads it)");
    return v;
  }

  std::vector<std::string> tokens(const char* attribute) const {
    const char* text = element->Attribute(attribute);
    std::vector<std::string> out;
    if (text == nullptr) return out;
    std::istringstream in(text);
    for (std::string t; in >> t;) out.push_back(t);
    return out;
  }

  std::optional<double> scalar(const char* attribute) const {
    const auto t = tokens(attribute);
    if (t.empty()) return std::nullopt;
    if (t.size() != 1) fail(attribute, "expected one number, found " + std::to_string(t.size()));
    return number(attribute, t[0]);
  }

  // "N v1 ... vN" with N a multiple of node_size; x values (every node's first) made strictly
  // increasing as Slicer's NodesFromString does.
  std::vector<double> nodes(const char* attribute, int node_size, bool required) const {
    const auto t = tokens(attribute);
    if (t.empty()) {
      if (required) fail(attribute, "missing");
      return {};
    }
    const double count = number(attribute, t[0]);
    if (count != std::floor(count) || count < 0) fail(attribute, "count '" + t[0] + "' is not a whole number");
    const auto n = static_cast<std::size_t>(count);
    if (n % node_size != 0)
      fail(attribute, "count " + t[0] + " is not a multiple of " + std::to_string(node_size) +
                          (node_size == 2 ? " (value, opacity pairs)" : " (value, r, g, b)"));
    if (n != t.size() - 1)
      fail(attribute, "count " + t[0] + " but " + std::to_string(t.size() - 1) + " numbers follow");
    if (n == 0 && required) fail(attribute, "has no nodes");
    std::vector<double> v(n);
    for (std::size_t i = 0; i < n; ++i) v[i] = number(attribute, t[i + 1]);
    if (raise_repeated_x(&v, node_size))
      warnings->push_back("preset '" + preset + "' attribute " + attribute +
                          ": repeated or decreasing values raised just above the previous one (as Slicer does)");
    return v;
  }
};

float unit(const AttributeReader& r, const char* attribute, double v) {
  if (!(v >= 0 && v <= 1)) r.fail(attribute, std::to_string(v) + " is outside [0, 1]");
  return static_cast<float>(v);
}

VolumeProperty read_property(const AttributeReader& r) {
  VolumeProperty p;
  p.name = r.preset;
  const std::vector<double> opacity = r.nodes("scalarOpacity", 2, true);
  const std::vector<double> color = r.nodes("colorTransfer", 4, true);
  const std::vector<double> gradient = r.nodes("gradientOpacity", 2, false);
  set_transfer_functions(&p, {opacity, color, gradient},
                         [&](const char* attribute, const std::string& why) { r.fail(attribute, why); });
  if (auto shade = r.scalar("shade")) p.shading.enabled = *shade != 0;
  if (auto v = r.scalar("ambient")) p.shading.ambient = unit(r, "ambient", *v);
  if (auto v = r.scalar("diffuse")) p.shading.diffuse = unit(r, "diffuse", *v);
  if (auto v = r.scalar("specular")) p.shading.specular = unit(r, "specular", *v);
  if (auto v = r.scalar("specularPower")) {
    if (!(*v >= 0 && *v <= 128)) r.fail("specularPower", std::to_string(*v) + " is outside [0, 128]");
    p.shading.shininess = static_cast<float>(*v);
  }
  if (auto v = r.scalar("interpolation")) p.interpolation = *v == 0 ? Filter::nearest : Filter::trilinear;
  const auto range = r.tokens("effectiveRange");
  if (!range.empty()) {
    if (range.size() != 2) r.fail("effectiveRange", "expected two numbers 'min max', found " + std::to_string(range.size()));
    const double lo = r.number("effectiveRange", range[0]), hi = r.number("effectiveRange", range[1]);
    if (hi >= lo) p.effective_range = std::pair{lo, hi};  // "0 -1" (max < min) means unset
  }
  set_blend_mode(&p);
  return p;
}

}  // namespace

PresetFile parse_slicer_presets(std::string_view xml, const std::string& source) {
  tinyxml2::XMLDocument doc;
  if (doc.Parse(xml.data(), xml.size()) != tinyxml2::XML_SUCCESS)
    throw Error(ErrorKind::format, source + ": not valid XML (" + std::string(doc.ErrorStr()) + ")");
  const tinyxml2::XMLElement* root = doc.RootElement();
  PresetFile file;
  int index = 0;
  for (const tinyxml2::XMLElement* e = root ? root->FirstChildElement("VolumeProperty") : nullptr; e;
       e = e->NextSiblingElement("VolumeProperty"), ++index) {
    const char* name = e->Attribute("name");
    AttributeReader reader{e, name && *name ? name : "#" + std::to_string(index), &file.warnings};
    try {
      file.presets.push_back(read_property(reader));
    } catch (const Error& error) {
      file.rejected.emplace_back(reader.preset, source + ": " + error.what());
    }
  }
  if (index == 0) throw Error(ErrorKind::format, source + ": no <VolumeProperty> elements under the root element");
  return file;
}

PresetFile read_slicer_presets(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(ErrorKind::io, path.string() + ": cannot open for reading");
  std::ostringstream text;
  text << in.rdbuf();
  if (path.extension() == ".json") return parse_slicer_volume_property_json(text.str(), path.string(), path.stem().string());
  return parse_slicer_presets(text.str(), path.string());
}

const VolumeProperty& find_preset(const PresetFile& file, std::string_view name, const std::string& source) {
  for (const VolumeProperty& p : file.presets)
    if (p.name == name) return p;
  for (const auto& [rejected, why] : file.rejected)
    if (rejected == name) throw Error(ErrorKind::format, why);
  std::string valid;
  for (const VolumeProperty& p : file.presets) valid += (valid.empty() ? "" : ", ") + p.name;
  throw Error(ErrorKind::argument, source + ": no preset '" + std::string(name) + "', expected one of: " + valid);
}

}  // namespace dasray
