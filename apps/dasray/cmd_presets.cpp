// dasray presets: the presets --preset accepts (dasray's own, the built-in clinical set) or
// those of a Slicer presets.xml, with their blend mode, shading and value range.
#include <cstdio>
#include <memory>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "dasray/transfer_function.h"
#include "dasray/volume_property.h"
#include "render_settings.h"

namespace dasray::cli {
namespace {

struct PresetsOptions {
  std::string presets_file;
  bool json = false;
};

nlohmann::json property_json(const VolumeProperty& p) {
  nlohmann::json j = {{"name", p.name},
                      {"mode", render_mode_name(p.mode)},
                      {"shade", p.shading.enabled},
                      {"ambient", p.shading.ambient},
                      {"diffuse", p.shading.diffuse},
                      {"specular", p.shading.specular},
                      {"specular_power", p.shading.shininess},
                      {"interpolation", filter_name(p.interpolation)},
                      {"value_range", {p.tf.value_lo(), p.tf.value_hi()}},
                      {"points", p.tf.points().size()},
                      {"gradient_opacity", !p.tf.gradient_opacity().empty() && p.tf.has_gradient_opacity()}};
  if (p.effective_range) j["effective_range"] = {p.effective_range->first, p.effective_range->second};
  return j;
}

void print_file(const char* title, const PresetFile& file) {
  std::printf("%s:\n", title);
  for (const VolumeProperty& p : file.presets)
    std::printf("  %-28s %-6s %-8s %s  values %g..%g%s\n", p.name.c_str(), render_mode_name(p.mode).c_str(),
                p.shading.enabled ? "shaded" : "flat", filter_name(p.interpolation).c_str(), p.tf.value_lo(),
                p.tf.value_hi(), p.tf.has_gradient_opacity() ? "  gradient opacity" : "");
  for (const auto& [name, why] : file.rejected) std::printf("  %-28s refused: %s\n", name.c_str(), why.c_str());
  for (const std::string& w : file.warnings) std::printf("  repaired: %s\n", w.c_str());
}

int run_presets(const PresetsOptions& o) {
  const PresetFile file = o.presets_file.empty() ? clinical_presets() : read_slicer_presets(o.presets_file);
  if (o.json) {
    nlohmann::json j = {{"source", o.presets_file.empty() ? "built-in" : o.presets_file},
                        {"presets", nlohmann::json::array()},
                        {"rejected", nlohmann::json::array()},
                        {"warnings", file.warnings}};
    if (o.presets_file.empty()) j["transfer_functions"] = preset_names();
    for (const VolumeProperty& p : file.presets) j["presets"].push_back(property_json(p));
    for (const auto& [name, why] : file.rejected) j["rejected"].push_back({{"name", name}, {"reason", why}});
    std::printf("%s\n", j.dump(2).c_str());
    return 0;
  }
  if (o.presets_file.empty()) {
    std::printf("transfer functions (colour and opacity only):\n ");
    for (const std::string& n : preset_names()) std::printf(" %s", n.c_str());
    std::printf("\n");
    print_file("clinical presets (Slicer's numbers; shading and blend mode included)", file);
  } else {
    print_file(o.presets_file.c_str(), file);
  }
  return 0;
}

}  // namespace

void add_presets_command(CLI::App& app, Action& action) {
  auto o = std::make_shared<PresetsOptions>();
  CLI::App* cmd = app.add_subcommand("presets", "List the presets --preset accepts, or those of a Slicer presets.xml");
  cmd->add_option("--presets-file", o->presets_file, "A 3D Slicer presets.xml or JSON volume-property file to list instead of the built-in set");
  cmd->add_flag("--json", o->json, "Print them as JSON");
  cmd->callback([o, &action] { action = [o] { return run_presets(*o); }; });
}

}  // namespace dasray::cli
