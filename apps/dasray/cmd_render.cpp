#include "commands.h"
namespace dasray::cli {
void add_render_command(CLI::App&, Action&) {}
void add_info_command(CLI::App&, Action&) {}
}  // namespace dasray::cli
