#pragma once
// Names the CLI and bench specs share for render parameters: `--mode das` on the command line
// and "mode": "das" in a bench spec mean the same RenderParams, and the same default transfer
// function is picked for a volume either way.
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "dasray/names.h"
#include "dasray/render.h"
#include "dasray/transfer_function.h"
#include "dasray/volume.h"

namespace dasray::cli {

// The names of modes, filters and distance functions are the library's (dasray/names.h).
using dasray::filter_name;
using dasray::parse_filter;
using dasray::parse_render_mode;
using dasray::render_mode_name;
using dasray::render_mode_names;

// How a command picks its transfer function: a TF file, else a grey window, else a preset
// (default: default_preset_name, dasray/first_picture.h: ct-bone for Hounsfield data, the
// percentile gray for anything else; the viewer's scan store calls the same rule).
struct TransferChoice {
  std::string preset;
  std::string tf_file;
  double window = 0, level = 0;
};
TransferFunction choose_transfer_function(const TransferChoice& choice, const Volume& volume);

// The keys `dasray render --json` prints for a render's counters (rays, samples,
// samples_per_ray, terminated_early, bisection_iterations, isovalue, threads, ...) and for its
// stage times (preprocess, sampling, drawing, total, in ms); `dasray bench` records the same.
nlohmann::json render_counters_json(const RenderStats& stats);
nlohmann::json stage_times_json(const StageTimes& times);

}  // namespace dasray::cli
