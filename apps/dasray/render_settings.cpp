#include "render_settings.h"

#include <utility>

#include "dasray/error.h"
#include "dasray/first_picture.h"

namespace dasray::cli {
namespace {

const std::vector<std::pair<std::string, RenderMode>> kModes = {{"fixed", RenderMode::fixed},
                                                                {"mip", RenderMode::mip},
                                                                {"iso", RenderMode::iso},
                                                                {"das", RenderMode::das},
                                                                {"das-iso", RenderMode::das_iso},
                                                                {"minip", RenderMode::minip},
                                                                {"aip", RenderMode::aip}};

}  // namespace

const std::vector<std::string>& render_mode_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const auto& [name, mode] : kModes) n.push_back(name);
    return n;
  }();
  return names;
}

RenderMode parse_render_mode(const std::string& name, const std::string& what) {
  for (const auto& [known, mode] : kModes)
    if (known == name) return mode;
  throw Error(ErrorKind::argument,
              what + " '" + name + "': expected one of fixed, mip, iso, das, das-iso");
}

std::string render_mode_name(RenderMode mode) {
  for (const auto& [name, known] : kModes)
    if (known == mode) return name;
  return "unknown";
}

Filter parse_filter(const std::string& name, const std::string& what) {
  if (name == "trilinear") return Filter::trilinear;
  if (name == "nearest") return Filter::nearest;
  throw Error(ErrorKind::argument, what + " '" + name + "': expected trilinear or nearest");
}

std::string filter_name(Filter filter) { return filter == Filter::nearest ? "nearest" : "trilinear"; }

std::string default_preset(const Volume& volume) { return default_preset_name(volume); }

TransferFunction choose_transfer_function(const TransferChoice& c, const Volume& volume) {
  if (!c.tf_file.empty()) return load_transfer_function(c.tf_file);
  if (c.window > 0) return make_window(c.level, c.window);
  return make_preset(c.preset.empty() ? default_preset(volume) : c.preset, volume);
}

nlohmann::json render_counters_json(const RenderStats& s) {
  return {{"rays", s.rays},
          {"pixels", s.pixels},
          {"samples", s.samples},
          {"samples_per_ray", s.samples_per_ray()},
          {"terminated_early", s.terminated_early},
          {"bisection_iterations", s.bisection_iterations},
          {"isovalue", s.isovalue},
          {"threads", s.threads}};
}

nlohmann::json stage_times_json(const StageTimes& t) {
  return {{"preprocess", t.preprocess_ms}, {"sampling", t.sampling_ms}, {"drawing", t.drawing_ms}, {"total", t.total_ms}};
}

}  // namespace dasray::cli
