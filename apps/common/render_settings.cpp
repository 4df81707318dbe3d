#include "render_settings.h"

#include "dasray/error.h"
#include "dasray/first_picture.h"

namespace dasray::cli {

TransferFunction choose_transfer_function(const TransferChoice& c, const Volume& volume) {
  if (!c.tf_file.empty()) return load_transfer_function(c.tf_file);
  if (c.window > 0) return make_window(c.level, c.window);
  return make_preset(c.preset.empty() ? default_preset_name(volume) : c.preset, volume);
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
