#pragma once
// `dasray render`'s options for callers other than the command line (the Python module): the
// same names, defaults and checks, parsed by the same CLI11 definition in cmd_render.cpp, so a
// keyword argument is validated exactly as its flag is.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "dasray/gradient_table.h"
#include "dasray/io_medical.h"
#include "dasray/prepared_volume.h"
#include "dasray/render.h"
#include "dasray/transfer_function.h"
#include "render_settings.h"

namespace dasray::cli {

// What `dasray render` decides once the volume is known (a clinical preset's mode and shading,
// the first-picture transfer function and isovalue, the view of a thin scan, framing to the
// content, smoothed gradients).
struct RenderDecision {
  RenderParams params;
  TransferFunction tf;
  // --smooth-gradients; null: none. Render with prepared.with_gradients(smooth_gradients).
  std::shared_ptr<const GradientTable> smooth_gradients;
};

struct RenderRequest {
  RenderParams params;
  TransferChoice tf;
  // The render command's decisions for `volume`, starting from `start` (params as the caller
  // adjusted them; `medical` may be null). Content framing builds (once) and reads the prepared
  // volume's macrocell grid; the lines it would print go to `notes` when given.
  std::function<RenderDecision(const RenderParams& start, const PreparedVolume& volume, const MedicalInfo* medical,
                               std::vector<std::string>* notes)>
      decide;
};

// Parses `args` (e.g. {"--mode", "das", "--no-jitter"}, no program name) as `dasray render`
// does. Throws CLI::ParseError (unknown option, value out of range) or dasray::Error
// (argument: a malformed --size, --crop, --clip or --view combination).
RenderRequest parse_render_request(std::vector<std::string> args);

struct RenderOptionInfo {
  std::string name;  // long name without dashes: "no-jitter"
  bool is_flag = false;
  std::string description;
};
// Every long option of `dasray render`, in registration order.
std::vector<RenderOptionInfo> render_option_infos();

}  // namespace dasray::cli
