#pragma once
// Each subcommand lives in its own cmd_*.cpp and registers itself on the CLI11 app. When the
// user picks it, its callback stores the action in `action`; main runs it inside one handler
// that maps dasray::Error to exit code 1 (usage errors, from CLI11, exit 2).
#include <CLI/CLI.hpp>

#include <functional>

namespace dasray::cli {

using Action = std::function<int()>;

void add_render_command(CLI::App& app, Action& action);
void add_info_command(CLI::App& app, Action& action);
void add_compare_command(CLI::App& app, Action& action);
void add_metrics_command(CLI::App& app, Action& action);
void add_convert_command(CLI::App& app, Action& action);
void add_serve_command(CLI::App& app, Action& action);
void add_bench_command(CLI::App& app, Action& action);
void add_slice_command(CLI::App& app, Action& action);
void add_presets_command(CLI::App& app, Action& action);

}  // namespace dasray::cli
