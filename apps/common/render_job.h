#pragma once
// `render` with its load-render-write step replaced (dasray-mpi): the options are parsed as
// for `dasray render`, then the runner does the work with them.
#include <functional>
#include <string>

#include "render_command.h"
#include "dasray/render.h"
#include "render_settings.h"
#include "volume_source.h"

namespace dasray::cli {

struct RenderJob {
  const VolumeSource& source;
  const TransferChoice& tf;
  const RenderParams& params;  // mode, size, camera, crop, ... as `dasray render` sets them
  std::string mode;            // the --mode name
  std::string output, float_output;
  bool json = false;
};
using RenderRunner = std::function<int(const RenderJob&)>;

// add_render_command() whose action hands the parsed job to `runner`.
void add_render_command(CLI::App& app, Action& action, RenderRunner runner);

}  // namespace dasray::cli
