#pragma once
// --view NAME on a command (view_presets.cpp): the views are the library's (dasray/view_presets.h).
#include <string>

#include "dasray/view_presets.h"

namespace CLI {
class App;
}

namespace dasray::cli {

using dasray::apply_view;
using dasray::find_view;
using dasray::kViewPresets;
using dasray::view_names;

// The --help text (every view with what the image shows where) and the option itself.
std::string view_help();
void add_view_option(CLI::App& command, std::string& view);

}  // namespace dasray::cli
