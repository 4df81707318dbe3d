#pragma once
// Each subcommand lives in its own cmd_*.cpp (render: apps/common/render_command.cpp, shared
// with dasray-mpi) and registers itself on the CLI11 app. When the user picks it, its callback
// stores the action in `action`; main runs it inside one handler and maps what it throws to the
// exit code: 2 for usage errors (CLI11's, and dasray::Error of kind argument), 1 for any other
// dasray::Error (bad file, bad data) or exception.
#include "render_command.h"

namespace dasray::cli {

void add_info_command(CLI::App& app, Action& action);
void add_compare_command(CLI::App& app, Action& action);
void add_metrics_command(CLI::App& app, Action& action);
void add_convert_command(CLI::App& app, Action& action);
#ifdef DASRAY_HAVE_SERVE
void add_serve_command(CLI::App& app, Action& action);
#endif
void add_bench_command(CLI::App& app, Action& action);
void add_slice_command(CLI::App& app, Action& action);
void add_presets_command(CLI::App& app, Action& action);

}  // namespace dasray::cli
