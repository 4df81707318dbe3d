// dasray serve: the interactive viewer. Loads the scan once, then serves the page and streams
// frames over a WebSocket (apps/serve/).
#include <chrono>
#include <cstdio>
#include <memory>

#include "commands.h"
#include "dasray/error.h"
#include "dasray/names.h"
#include "dasray/frame_memory.h"
#include "http_server.h"
#include "http_routes.h"
#include "server_context.h"
#include "volume_source.h"

namespace dasray::cli {
namespace {

struct ServeOptions {
  VolumeSource source;
  std::string root;
  std::string host = "127.0.0.1";
  unsigned short port = 8080;
  std::vector<std::string> allowed_hosts;
  serve::ViewRequest view;  // the page's starting mode and DAS steps (sent by /api/info)
  std::string labels, label_colors;  // a label map shown over the slices and as 3D surfaces
};

int run_serve(const ServeOptions& o) {
  serve::ServerOptions options;
  options.host = o.host;
  options.port = o.port;
  options.allowed_hosts = o.allowed_hosts;
  if (o.view.d2 < o.view.d1) throw Error(ErrorKind::argument, "--d2 must be at least --d1");
  options.view_defaults = o.view;
  if (!o.root.empty()) {
    if (!std::filesystem::is_directory(o.root))
      throw Error(ErrorKind::argument, "--root '" + o.root + "': not a folder");
    options.root = std::filesystem::path(o.root);
  }
  if (serve::needs_token(o.host)) options.token = serve::random_token();
  keep_frame_memory_resident();  // before the render thread faults its heap in
  serve::ServerContext ctx(options);
  if (!o.source.input.empty() || !o.source.phantom.empty()) {
    const auto start = std::chrono::steady_clock::now();
    MedicalInfo info;
    Volume volume = o.source.load(&info);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    serve::ScanExtras extras{&info, nullptr};
    if (!o.labels.empty()) extras.labels = serve::load_scan_labels(o.labels, o.label_colors, volume);
    auto scan = serve::prepare_scan(std::move(volume), o.source.describe(), ctx.store().next_id(), ms, extras);
    std::fprintf(stderr, "dasray serve: %s loaded in %.0f ms, prepared in %.0f ms\n", scan->name.c_str(),
                 scan->load_ms, scan->preprocess_ms);
    ctx.store().set(std::move(scan));
    serve::warm_info(ctx);
  } else if (!o.labels.empty()) {
    throw Error(ErrorKind::argument, "--labels needs the scan they belong to (FILE, DIR or --phantom NAME)");
  } else if (!options.root) {
    throw Error(ErrorKind::argument, "give a scan (FILE, DIR or --phantom NAME), or --root DIR to pick one in the page");
  }
  serve::run_server(ctx);
  return 0;
}

}  // namespace

void add_serve_command(CLI::App& app, Action& action) {
  auto o = std::make_shared<ServeOptions>();
  CLI::App* cmd = app.add_subcommand(
      "serve",
      "Serve an interactive viewer in the browser (orbit, presets, window/level, progressive refinement). "
      "Binds 127.0.0.1 by default; any other address requires the random token printed in the URL.");
  o->source.add_options(*cmd);
  cmd->add_option("--root", o->root, "Folder whose scans the page's file picker lists (nothing outside it)");
  cmd->add_option("--host", o->host, "Address to bind (127.0.0.1; others need the printed token)");
  cmd->add_option("--allow-host", o->allowed_hosts,
                  "A host name the browser may use for this server besides its address and localhost "
                  "(repeatable; other Host headers are refused: DNS rebinding)");
  cmd->add_option("--port", o->port, "TCP port (0 picks a free one; the URL printed says which)");
  cmd->add_option("--mode", o->view.mode, "The page's starting render mode")->check(CLI::IsMember(render_mode_names()));
  cmd->add_option("--d1", o->view.d1, "The page's starting DAS smallest step D1 (voxels)")
      ->check(CLI::Range(serve::kMinDasStep, serve::kMaxDasStep));
  cmd->add_option("--d2", o->view.d2, "The page's starting DAS largest step D2 (voxels)")
      ->check(CLI::Range(serve::kMinDasStep, serve::kMaxDasStep));
  cmd->add_option("--distance", o->view.distance, "The page's starting depth weighting")
      ->check(CLI::IsMember(distance_function_names()));
  cmd->add_flag("--preintegrate", o->view.preintegrate, "The page starts with pre-integrated classification on");
  cmd->add_option("--das-rule", o->view.das_rule, "The page's starting DAS step rule: paper or bounded")
      ->check(CLI::IsMember({"paper", "bounded"}));
  cmd->add_option("--das-tolerance", o->view.das_tolerance, "The page's starting tolerance of the bounded DAS rule")
      ->check(CLI::Range(serve::kMinDasTolerance, serve::kMaxDasTolerance));
  cmd->add_option("--labels", o->labels,
                  "Label map (integer NIfTI/NRRD/MHD) shown over the slices and as surfaces in 3D (fixed mode)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--label-colors", o->label_colors,
                  "Label colours: ITK-SNAP label description or Slicer .ctbl/.txt table")
      ->check(CLI::ExistingFile);
  cmd->callback([o, &action] { action = [o] { return run_serve(*o); }; });
}

}  // namespace dasray::cli
