// dasray: render volumes, inspect them, compare images. Exit codes: 0 ok, 1 runtime error
// (bad file, bad data), 2 usage error (CLI11's parse errors and dasray::Error of kind argument).
#include <cstdio>
#include <exception>

#include "commands.h"
#include "dasray/error.h"

int main(int argc, char** argv) {
  CLI::App app{"dasray: CPU volume ray casting for CT/MRI (dynamic adaptive sampling)"};
  app.require_subcommand(1);
  dasray::cli::Action action;
  dasray::cli::add_render_command(app, action);
  dasray::cli::add_info_command(app, action);
  dasray::cli::add_compare_command(app, action);
  dasray::cli::add_metrics_command(app, action);
  dasray::cli::add_convert_command(app, action);
#ifdef DASRAY_HAVE_SERVE
  dasray::cli::add_serve_command(app, action);
#endif
  dasray::cli::add_bench_command(app, action);
  dasray::cli::add_slice_command(app, action);
  dasray::cli::add_presets_command(app, action);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "dasray: %s (see --help)\n", e.what());
    return 2;
  }
  try {
    return action ? action() : 2;
  } catch (const dasray::Error& e) {
    std::fprintf(stderr, "dasray: %s\n", e.what());
    return e.kind() == dasray::ErrorKind::argument ? 2 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dasray: %s\n", e.what());
    return 1;
  }
}
