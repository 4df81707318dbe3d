#pragma once
// Names the CLI and bench specs share for render parameters: `--mode das` on the command line
// and "mode": "das" in a bench spec mean the same RenderParams, and the same default transfer
// function is picked for a volume either way.
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "dasray/render.h"
#include "dasray/transfer_function.h"
#include "dasray/volume.h"

namespace dasray::cli {

// fixed, mip, iso, das, das-iso; throws argument naming `what` (e.g. "--mode") otherwise.
RenderMode parse_render_mode(const std::string& name, const std::string& what = "mode");
const std::vector<std::string>& render_mode_names();
std::string render_mode_name(RenderMode mode);
// trilinear or nearest; throws argument naming `what` otherwise.
Filter parse_filter(const std::string& name, const std::string& what = "filter");
std::string filter_name(Filter filter);

// How a command picks its transfer function: a TF file, else a grey window, else a preset
// (default: default_preset_name, dasray/first_picture.h: ct-bone for Hounsfield data, the
// percentile gray for anything else).
struct TransferChoice {
  std::string preset;
  std::string tf_file;
  double window = 0, level = 0;
};
std::string default_preset(const Volume& volume);
TransferFunction choose_transfer_function(const TransferChoice& choice, const Volume& volume);

// The keys `dasray render --json` prints for a render's counters (rays, samples,
// samples_per_ray, terminated_early, bisection_iterations, isovalue, threads, ...) and for its
// stage times (preprocess, sampling, drawing, total, in ms); `dasray bench` records the same.
nlohmann::json render_counters_json(const RenderStats& stats);
nlohmann::json stage_times_json(const StageTimes& times);

}  // namespace dasray::cli
