// dasray render: load or build a volume, render it, write a PNG, report counters and times.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>

#include <nlohmann/json.hpp>

#include "clip_options.h"
#include "commands.h"
#include "dasray/error.h"
#include "dasray/image.h"
#include "dasray/render.h"
#include "render_request.h"
#include "render_settings.h"
#include "view_presets.h"
#include "volume_source.h"

namespace dasray::cli {
namespace {

struct RenderOptions {
  VolumeSource source;
  std::string mode = "fixed";
  std::string filter = "trilinear";
  std::string step_gradient = "nearest";
  std::string distance = "none";
  TransferChoice tf;
  std::string size = "512x512";
  std::string output = "dasray.png";
  std::string float_output;
  std::string view;  // --view preset; empty: --azimuth/--elevation alone
  std::string crop, clip;  // --crop / --clip comma lists; empty: none
  double isovalue = NAN;
  bool no_jitter = false, no_early_termination = false, no_shading = false, no_skip_empty = false, shade_on_the_fly = false;
  bool stats = false, json = false;
  RenderParams params;
};

std::pair<int, int> parse_size(const std::string& text) {
  int w = 0, h = 0;
  char tail = 0;
  if (std::sscanf(text.c_str(), "%dx%d%c", &w, &h, &tail) != 2 || w <= 0 || h <= 0)
    throw Error(ErrorKind::argument, "--size '" + text + "': expected WIDTHxHEIGHT, e.g. 512x512");
  return {w, h};
}

void print_stats(const RenderStats& s, double load_ms) {
  std::printf("rays %lld  samples %lld  samples/ray %.1f  early-terminated %lld  threads %d\n",
              static_cast<long long>(s.rays), static_cast<long long>(s.samples), s.samples_per_ray(),
              static_cast<long long>(s.terminated_early), s.threads);
  std::printf("times (ms): load %.1f  preprocess %.1f  sampling %.1f  drawing %.1f  total %.1f\n", load_ms,
              s.times.preprocess_ms, s.times.sampling_ms, s.times.drawing_ms, s.times.total_ms);
}

nlohmann::json stats_json(const RenderStats& s, double load_ms, const RenderOptions& o, const Volume& v,
                          const std::string& tf_name) {
  nlohmann::json j = render_counters_json(s);
  j["mode"] = o.mode;
  j["step"] = o.params.step_voxels;
  j["transfer_function"] = tf_name;
  j["dims"] = {v.dims().x, v.dims().y, v.dims().z};
  j["output"] = o.output;
  j["times_ms"] = stage_times_json(s.times);
  j["times_ms"]["load"] = load_ms;
  return j;
}

// Turns the option strings into o.params (the checks CLI11 cannot express); throws argument.
void prepare_params(RenderOptions& o) {
  const auto [width, height] = parse_size(o.size);
  RenderParams& p = o.params;
  p.width = width;
  p.height = height;
  p.mode = parse_render_mode(o.mode, "--mode");
  p.das.step_gradient = parse_filter(o.step_gradient, "--step-gradient");
  p.distance.fn = parse_distance_function(o.distance);
  p.filter = parse_filter(o.filter, "--filter");
  p.jitter = !o.no_jitter;
  p.early_termination = !o.no_early_termination;
  p.empty_space_skipping = !o.no_skip_empty;
  p.shade_from_table = !o.shade_on_the_fly;
  p.shading.enabled = !o.no_shading;
  p.isovalue = o.isovalue;
  if (!o.view.empty()) apply_view(o.view, p.camera);
  if (!o.crop.empty()) p.crop = parse_crop(o.crop);
  if (!o.clip.empty()) p.clip = parse_clip(o.clip);
}

int run_render(RenderOptions& o) {
  prepare_params(o);
  const RenderParams& p = o.params;
  const int width = p.width, height = p.height;

  const auto load_start = std::chrono::steady_clock::now();
  const Volume volume = o.source.load();
  const double load_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - load_start).count();
  const TransferFunction tf = choose_transfer_function(o.tf, volume);
  const RenderResult result = render(volume, tf, p);

  write_png(o.output, to_rgb8(result.image));
  if (!o.float_output.empty()) write_float_image(o.float_output, result.image);
  if (o.json) {
    std::printf("%s\n", stats_json(result.stats, load_ms, o, volume, tf.name()).dump(2).c_str());
  } else {
    std::printf("%s -> %s (%dx%d, %s, %s)\n", o.source.describe().c_str(), o.output.c_str(), width, height,
                o.mode.c_str(), tf.name().c_str());
    print_stats(result.stats, load_ms);
  }
  return 0;
}

// Every option of `dasray render` on `cmd`, stored in `o` (the command and the Python module).
void add_render_options(CLI::App* cmd, RenderOptions* o) {
  o->source.add_options(*cmd);
  cmd->add_option("--mode", o->mode,
                  "fixed (Levoy compositing), mip, iso (first-hit isosurface), das (dynamic adaptive sampling), "
                  "das-iso (first DAS crossing)")
      ->check(CLI::IsMember(render_mode_names()));
  cmd->add_option("--d1", o->params.das.d1, "DAS smallest step D1 (voxels)")->check(CLI::Range(0.001, 64.0));
  cmd->add_option("--d2", o->params.das.d2, "DAS largest step D2 (voxels)")->check(CLI::Range(0.001, 64.0));
  cmd->add_option("--d-material", o->params.das.d_material,
                  "DAS largest step inside non-transparent material (voxels; 0 = D2, the paper)")
      ->check(CLI::Range(0.0, 64.0));
  cmd->add_flag("--shade-on-the-fly", o->shade_on_the_fly,
                "Shade with central differences of the reconstructed field at each sample instead of the trilinear gradient table");
  cmd->add_flag("--enhance", o->params.enhance,
                "Fuzzy-enhance the volume first (Pal-King + INT); its automatic threshold becomes the default --iso");
  cmd->add_option("--fuzzy-iterations", o->params.fuzzy.iterations, "How many times INT is applied")
      ->check(CLI::Range(0, 16));
  cmd->add_option("--distance", o->distance, "Depth weighting (eq. 15-19): none, step, f1, f2, f3, f4")
      ->check(CLI::IsMember({"none", "step", "f1", "f2", "f3", "f4"}));
  cmd->add_option("--distance-k", o->params.distance.k, "Step function edge k (fraction of the volume diagonal)")
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--distance-high", o->params.distance.high, "Weight at the entry / before k")->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--distance-low", o->params.distance.low, "Weight at the far end / after k")->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--epsilon", o->params.das.epsilon, "DAS bisection tolerance (voxels)")->check(CLI::PositiveNumber);
  cmd->add_option("--max-iterations", o->params.das.max_iterations, "DAS bisection iteration cap")
      ->check(CLI::Range(0, 64));
  cmd->add_option("--step-gradient", o->step_gradient, "DAS step gradient: nearest (the paper) or trilinear")
      ->check(CLI::IsMember({"nearest", "trilinear"}));
  cmd->add_option("--filter", o->filter, "Reconstruction: trilinear or nearest")
      ->check(CLI::IsMember({"trilinear", "nearest"}));
  cmd->add_option("--preset", o->tf.preset, "ct-bone, ct-soft, ct-angio, ct-lung, gray (default: ct-bone for HU data, else gray)");
  cmd->add_option("--tf", o->tf.tf_file, "Transfer function JSON file");
  cmd->add_option("--window", o->tf.window, "Grey window width (data units); with --level")->check(CLI::PositiveNumber);
  cmd->add_option("--level", o->tf.level, "Grey window centre (data units)");
  add_view_option(*cmd, o->view);
  cmd->add_option("--azimuth", o->params.camera.azimuth_deg,
                  "Degrees about the up axis (0 = anterior view, 90 = from the patient's left); with --view, added to it");
  cmd->add_option("--elevation", o->params.camera.elevation_deg,
                  "Degrees above the horizon (90 = from above the head); with --view, added to it")
      ->check(CLI::Range(-90.0, 90.0));
  cmd->add_option("--zoom", o->params.camera.zoom, "Magnification (> 0)")->check(CLI::PositiveNumber);
  cmd->add_flag("--ortho", o->params.camera.orthographic, "Orthographic projection");
  cmd->add_option("--crop", o->crop, "Crop box x0,x1,y0,y1,z0,z1: voxel index ranges kept, inclusive");
  cmd->add_option("--clip", o->clip, "Clip plane nx,ny,nz,d in world (LPS) mm: keeps the side n.p <= d");
  cmd->add_option("--size", o->size, "Image size WIDTHxHEIGHT");
  cmd->add_option("--step", o->params.step_voxels, "Step in voxels (smallest spacing)")->check(CLI::Range(0.001, 64.0));
  cmd->add_option("--threads", o->params.threads, "Worker threads (0 = all cores)")->check(CLI::Range(0, 1024));
  cmd->add_option("--iso", o->isovalue, "Isovalue T for iso and DAS modes (default: the TF's first opaque value)");
  cmd->add_option("--termination-opacity", o->params.termination_opacity, "Early ray termination threshold")
      ->check(CLI::Range(0.01, 1.0));
  cmd->add_flag("--no-jitter", o->no_jitter, "Start every ray at the segment midpoint (shows wood grain)");
  cmd->add_flag("--no-early-termination", o->no_early_termination, "Composite every ray to its exit");
  cmd->add_flag("--no-skip-empty", o->no_skip_empty,
                "Sample empty macrocells too (for DAS: the paper's step rule alone, no safe skipping)");
  cmd->add_flag("--no-shading", o->no_shading, "Emission only, no Blinn-Phong");
  cmd->add_option("-o,--output", o->output, "Output PNG");
  cmd->add_option("--float-output", o->float_output, "Also write the premultiplied float RGBA image");
  cmd->add_flag("--stats", o->stats, "Print counters and stage times (always on without --json)");
  cmd->add_flag("--json", o->json, "Print counters and stage times as one JSON object");
}

}  // namespace

void add_render_command(CLI::App& app, Action& action) {
  auto o = std::make_shared<RenderOptions>();
  CLI::App* cmd = app.add_subcommand("render", "Render a volume to a PNG");
  add_render_options(cmd, o.get());
  cmd->callback([o, &action] { action = [o] { return run_render(*o); }; });
}

RenderRequest parse_render_request(std::vector<std::string> args) {
  CLI::App app{"dasray render"};
  RenderOptions o;
  add_render_options(&app, &o);
  std::reverse(args.begin(), args.end());  // CLI11 takes the arguments last first
  app.parse(args);
  prepare_params(o);
  return {o.params, o.tf};
}

std::vector<RenderOptionInfo> render_option_infos() {
  CLI::App app{"dasray render"};
  RenderOptions o;
  add_render_options(&app, &o);
  std::vector<RenderOptionInfo> infos;
  for (const CLI::Option* option : app.get_options()) {
    if (option->get_lnames().empty()) continue;  // the positional input and --help's short form
    infos.push_back({option->get_lnames().front(), option->get_expected_min() == 0, option->get_description()});
  }
  return infos;
}

}  // namespace dasray::cli
