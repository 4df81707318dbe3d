#pragma once
// `dasray render`'s options for callers other than the command line (the Python module): the
// same names, defaults and checks, parsed by the same CLI11 definition in cmd_render.cpp, so a
// keyword argument is validated exactly as its flag is.
#include <string>
#include <vector>

#include "dasray/render.h"
#include "render_settings.h"

namespace dasray::cli {

struct RenderRequest {
  RenderParams params;
  TransferChoice tf;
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
