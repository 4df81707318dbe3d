// Placeholder until the metrics module lands (issue 4); replaced by cmd_compare.cpp.
#include "commands.h"

namespace dasray::cli {
void add_compare_command(CLI::App&, Action&) {}
void add_metrics_command(CLI::App&, Action&) {}
}  // namespace dasray::cli
