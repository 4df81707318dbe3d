// The --view option of dasray render (the presets themselves are in dasray/view_presets.h).
#include "view_option.h"

#include <CLI/CLI.hpp>

namespace dasray::cli {

std::string view_help() {
  std::string help =
      "Standard view (radiological, patient LPS); --azimuth/--elevation are then added as offsets "
      "(the summed elevation must stay within -90..90):";
  for (const ViewPreset& v : kViewPresets) help += "\n  " + std::string(v.name) + ": " + std::string(v.layout);
  return help;
}

void add_view_option(CLI::App& command, std::string& view) {
  command.add_option("--view", view, view_help())->check(CLI::IsMember(view_names()));
}

}  // namespace dasray::cli
