#pragma once
// `dasray render` as a CLI11 subcommand (render_command.cpp), shared by the CLI and dasray-mpi:
// when the user picks it, its callback stores the action in `action` for main to run.
#include <CLI/CLI.hpp>

#include <functional>

namespace dasray::cli {

using Action = std::function<int()>;

void add_render_command(CLI::App& app, Action& action);

}  // namespace dasray::cli
