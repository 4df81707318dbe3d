// dasray render: load or build a volume, render it, write a PNG, report counters and times.
// Shared by the CLI, dasray-mpi (which replaces the load-render-write step) and the Python
// module (parse_render_request, decide_render).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "clinical_choice.h"
#include "clip_options.h"
#include "render_command.h"
#include "dasray/error.h"
#include "dasray/first_picture.h"
#include "dasray/image.h"
#include "dasray/gradient_table.h"
#include "dasray/macrocell_grid.h"
#include "dasray/prepared_volume.h"
#include "dasray/smooth.h"
#include "dasray/render.h"
#include "render_job.h"
#include "label_options.h"
#include "render_request.h"
#include "render_settings.h"
#include "view_option.h"
#include "volume_source.h"

namespace dasray::cli {
namespace {

struct RenderOptions {
  VolumeSource source;
  std::string mode = "fixed";
  std::string filter = "trilinear";
  std::string step_gradient = "nearest";
  std::string das_rule = "paper";
  std::string distance = "none";
  TransferChoice tf;
  std::string presets_file;  // --presets-file: a Slicer presets.xml for --preset
  std::string size = "512x512";
  std::string output = "dasray.png";
  std::string float_output;
  std::string view;  // --view preset; empty: --azimuth/--elevation alone
  std::string crop, clip;  // --crop / --clip comma lists; empty: none
  double isovalue = NAN;
  bool no_jitter = false, no_early_termination = false, no_shading = false, no_skip_empty = false, shade_on_the_fly = false;
  bool json = false;
  std::string fit = "content";  // --fit: content (what the TF shows) or box (the volume or crop box)
  bool strict = false;          // --strict: an empty image exits 1
  double smooth_gradients_mm = 0;  // --smooth-gradients SIGMA: shade from a Gaussian-smoothed field
  bool angles_given = false;    // --azimuth, --elevation or --view given: keep the user's view
  bool mode_given = false, filter_given = false;  // --mode / --filter given: they beat a preset's
  RenderParams params;
  LabelOptions labels;  // --labels ...: dasray render only (not the server's or Python's requests)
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

// Fails before any work when `path` names a folder or its folder does not exist (the render
// would otherwise be spent and the write fail at the end).
void check_output_path(const std::string& path, const std::string& what) {
  std::error_code ec;
  const std::filesystem::path target = path;
  if (std::filesystem::is_directory(target, ec))
    throw Error(ErrorKind::io, what + " '" + path + "' is a directory, expected a file name (e.g. " +
                                   (target / "dasray.png").string() + ")");
  const std::filesystem::path parent = target.parent_path();
  if (!parent.empty() && !std::filesystem::is_directory(parent, ec))
    throw Error(ErrorKind::io, "cannot write " + path + ": folder '" + parent.string() + "' does not exist");
}

// Which choices the user made on the command line, so the defaults leave them alone.
void note_what_was_given(const CLI::App& cmd, RenderOptions* o) {
  o->angles_given = cmd.count("--azimuth") + cmd.count("--elevation") + cmd.count("--view") > 0;
  o->mode_given = cmd.count("--mode") > 0;
  o->filter_given = cmd.count("--filter") > 0;
}

// Turns the option strings into o.params (the checks CLI11 cannot express); throws argument.
void prepare_params(RenderOptions& o) {
  const auto [width, height] = parse_size(o.size);
  RenderParams& p = o.params;
  p.width = width;
  p.height = height;
  p.mode = parse_render_mode(o.mode, "--mode");
  p.das.step_gradient = parse_filter(o.step_gradient, "--step-gradient");
  p.das.rule = parse_das_rule(o.das_rule, "--das-rule");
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

// What `dasray render` decides once the volume is known: a clinical preset's shading and blend
// mode, the first-picture defaults, the view of a thin scan, framing to the content, smoothed
// gradients. Shared with the Python module, so both make the same picture of the same options.
// Framing to the content uses (and builds, the first time) the prepared volume's macrocell grid.
RenderDecision decide_render(RenderOptions& o, const RenderParams& start, const PreparedVolume& prepared,
                             const MedicalInfo* medical, const std::function<void(const std::string&)>& note) {
  const Volume& volume = prepared.volume();
  RenderDecision d;
  d.params = start;
  RenderParams& p = d.params;
  const int width = p.width, height = p.height;
  if (const std::string guess = o.source.orientation_guess(); !guess.empty())
    note(guess + " (set it with --orientation CODE or --flip x|y|z)");
  // A Slicer-style preset (built-in clinical or --presets-file) brings its shading and blend mode.
  const std::optional<VolumeProperty> property = o.tf.tf_file.empty() && o.tf.window <= 0
                                                     ? find_volume_property(o.tf.preset, o.presets_file)
                                                     : std::nullopt;
  if (property) {
    apply_volume_property(*property, o.mode_given, o.filter_given, o.no_shading, &p);
    o.mode = render_mode_name(p.mode);  // what the report prints
  }
  TransferFunction& tf = d.tf;
  if (property) {
    tf = property->tf;
  } else if (o.tf.tf_file.empty() && o.tf.window <= 0 && o.tf.preset.empty()) {
    const FirstPicture first = choose_first_picture(volume, medical, p.mode);
    tf = first.tf;
    if (std::isnan(p.isovalue) && !p.enhance) p.isovalue = first.isovalue;
    note(first.reason);
  } else {
    tf = choose_transfer_function(o.tf, volume);
  }
  if (std::string why; !o.no_shading && too_few_slices_to_shade(volume, &why)) {
    p.shading.enabled = false;
    note(why);
  }
  if (!o.angles_given) {
    std::string why;
    p.camera = default_view_for_shape(volume, p.camera, &why);
    if (!why.empty()) note(why);
  }
  if (o.fit == "content" && !p.enhance) {
    const double iso = std::isnan(p.isovalue) ? tf.first_opaque_value() : p.isovalue;
    std::vector<Vec3> points;
    const std::optional<Box> visible = visible_index_box(volume, prepared.macrocells(), tf, p.mode, iso, p.crop, &points);
    p.camera = visible ? fit_camera_to_points(p.camera, volume, points, width, height)
                       : fit_camera_to_box(p.camera, volume, crop_index_box(volume, p.crop), width, height);
  } else if (p.crop) {
    // --fit box with a crop: the crop box's bounding sphere, so the kept part is centred.
    const Box b = crop_index_box(volume, p.crop);
    const Vec3 half = mul((b.hi - b.lo) * 0.5, volume.spacing_mm());
    if (b.hi.x > b.lo.x && b.hi.y > b.lo.y && b.hi.z > b.lo.z) {
      p.camera.fit_center_mm = volume.origin_mm() + volume.direction() * mul((b.lo + b.hi) * 0.5, volume.spacing_mm());
      p.camera.fit_radius_mm = length(half);
    }
  }
  if (o.smooth_gradients_mm > 0 && p.filter == Filter::cubic)
    throw Error(ErrorKind::argument, "--smooth-gradients: not with --filter cubic (the spline shades from its own gradient)");
  if (o.smooth_gradients_mm > 0)
    d.smooth_gradients = std::make_shared<GradientTable>(gaussian_smoothed(volume, o.smooth_gradients_mm),
                                                         p.exact_gradients ? GradientFormat::exact : GradientFormat::compact);
  return d;
}

int run_render(RenderOptions& o, const RenderRunner& runner) {
  prepare_params(o);
  if (runner) {
    // The first-picture defaults read the whole volume (its histogram, what the TF shows), which
    // no rank of dasray-mpi holds: it frames the box and takes presets as given.
    if (!o.json && o.fit == "content")
      std::fprintf(stderr, "dasray: framing the volume's box (--fit content needs the whole volume on one rank)\n");
    if (o.labels.given()) throw Error(ErrorKind::unsupported, "--labels: not drawn by dasray-mpi");
    return runner(RenderJob{o.source, o.tf, o.params, o.mode, o.output, o.float_output, o.json});
  }
  // What the defaults chose: one line each on stderr, or with --json the "notes" array (so
  // that stdout and stderr merged still parse).
  std::vector<std::string> notes;
  auto note = [&](const std::string& line) {
    if (o.json)
      notes.push_back(line);
    else
      std::fprintf(stderr, "dasray: %s\n", line.c_str());
  };
  check_output_path(o.output, "-o");
  if (!o.float_output.empty()) check_output_path(o.float_output, "--float-output");

  const auto load_start = std::chrono::steady_clock::now();
  MedicalInfo medical;
  const Volume volume = o.source.load(&medical);
  const double load_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - load_start).count();
  const PreparedVolume prepared = PreparedVolume::borrow(volume);
  const RenderDecision d = decide_render(o, o.params, prepared, &medical, note);
  const LabelRender labelled = o.labels.prepare(volume, d.params, d.tf, o.json);
  const TransferFunction& tf = labelled.tf;
  const RenderParams& p = labelled.params;
  const RenderResult result = render(prepared.with_gradients(d.smooth_gradients), tf, p);
  const bool empty = image_is_empty(result.image);
  if (empty)
    std::fprintf(stderr, "dasray: warning: the image is empty: %s%s\n",
                 empty_render_reason(volume, tf, p, result.stats.isovalue).c_str(),
                 o.strict ? " (--strict: exit 1)" : "");

  write_png(o.output, to_rgb8(result.image));
  if (!o.float_output.empty()) write_float_image(o.float_output, result.image);
  if (o.json) {
    nlohmann::json j = stats_json(result.stats, load_ms, o, volume, tf.name());
    j["notes"] = notes;
    j["empty"] = empty;
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    std::printf("%s -> %s (%dx%d, %s, %s)\n", o.source.describe().c_str(), o.output.c_str(), p.width, p.height,
                o.mode.c_str(), tf.name().c_str());
    print_stats(result.stats, load_ms);
  }
  return empty && o.strict ? 1 : 0;
}

// Every option of `dasray render` on `cmd`, stored in `o` (the command and the Python module).
void add_render_options(CLI::App* cmd, RenderOptions* o) {
  o->source.add_options(*cmd);
  cmd->add_option("--mode", o->mode,
                  "fixed (Levoy compositing), mip, iso (first-hit isosurface), das (dynamic adaptive sampling), "
                  "das-iso (first DAS crossing), minip / aip (minimum / average intensity, grey with --window/--level)")
      ->check(CLI::IsMember(render_mode_names()));
  cmd->add_option("--d1", o->params.das.d1, "DAS smallest step D1 (voxels)")->check(CLI::Range(0.001, 64.0));
  cmd->add_option("--d2", o->params.das.d2, "DAS largest step D2 (voxels)")->check(CLI::Range(0.001, 64.0));
  cmd->add_option("--d-material", o->params.das.d_material,
                  "DAS largest step inside non-transparent material (voxels; 0 = D2, the paper)")
      ->check(CLI::Range(0.0, 64.0));
  cmd->add_option("--das-rule", o->das_rule,
                  "DAS step rule: paper (eq. 8-9 with --d-material, the paper's tables) or bounded (the longest "
                  "step a per-block gradient bound certifies within --das-tolerance)")
      ->check(CLI::IsMember({"paper", "bounded"}));
  cmd->add_option("--das-tolerance", o->params.das.tolerance,
                  "Bounded DAS rule: largest opacity error of one piece, weighted by the transmittance in front")
      ->check(CLI::Range(1e-6, 1.0));
  cmd->add_flag("--preintegrate", o->params.preintegrate,
                "Pre-integrated classification (fixed, das): each segment between two samples is classified from "
                "both end values, exact for a linearly varying value");
  cmd->add_flag("--shade-on-the-fly", o->shade_on_the_fly,
                "Shade with central differences of the reconstructed field at each sample instead of the trilinear gradient table");
  cmd->add_flag("--exact-gradients", o->params.exact_gradients,
                "Shade and step DAS from the exact int16 x 3 gradient table (6 bytes a voxel) instead of the compact 3-byte one");
  cmd->add_flag("--enhance", o->params.enhance,
                "Fuzzy-enhance the volume first (Pal-King + INT); its automatic threshold becomes the default --iso");
  cmd->add_option("--fuzzy-iterations", o->params.fuzzy.iterations, "How many times INT is applied")
      ->check(CLI::Range(0, 16));
  cmd->add_option("--distance", o->distance, "Depth weighting (eq. 15-19): none, step, f1, f2, f3, f4")
      ->check(CLI::IsMember(distance_function_names()));
  cmd->add_option("--distance-k", o->params.distance.k, "Step function edge k (fraction of the volume diagonal)")
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--distance-high", o->params.distance.high, "Weight at the entry / before k")->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--distance-low", o->params.distance.low, "Weight at the far end / after k")->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--epsilon", o->params.das.epsilon, "DAS bisection tolerance (voxels)")->check(CLI::PositiveNumber);
  cmd->add_option("--max-iterations", o->params.das.max_iterations, "DAS bisection iteration cap")
      ->check(CLI::Range(0, 64));
  cmd->add_option("--step-gradient", o->step_gradient, "DAS step gradient: nearest (the paper) or trilinear")
      ->check(CLI::IsMember(filter_names()));
  cmd->add_option("--filter", o->filter, "Reconstruction: trilinear, nearest or cubic (tricubic B-spline, for thick-slice scans; slower)")
      ->check(CLI::IsMember(filter_names()));
  cmd->add_option("--preset", o->tf.preset,
                  "ct-bone, ct-soft, ct-angio, ct-lung (HU); mr-default, mr-mip, gray, gray-mip (foreground "
                  "percentiles); or a clinical preset with its shading and blend mode (CT-Bone, CT-MIP, "
                  "MR-Default, X-ray, ...: 'dasray presets'). Default: chosen from the modality and range, printed on stderr");
  cmd->add_option("--presets-file", o->presets_file,
                  "A 3D Slicer presets.xml or JSON volume-property file; --preset then names one of its presets ('dasray presets --presets-file FILE' lists them)");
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
  cmd->add_option("-o,--output", o->output, "Output PNG (default: ./dasray.png)");
  cmd->add_option("--fit", o->fit,
                  "Framing: content (the box of what the transfer function shows fills ~80 % of the frame; default) "
                  "or box (the volume's, or the crop's, bounding sphere)")
      ->check(CLI::IsMember({"content", "box"}));
  cmd->add_option("--smooth-gradients", o->smooth_gradients_mm,
                  "Shade (and step DAS) with gradients of the field smoothed by a Gaussian of SIGMA mm: removes the "
                  "terraces of thick-slice scans; values stay trilinear")
      ->check(CLI::Range(0.0, 50.0));
  cmd->add_flag("--strict", o->strict, "Exit 1 when the image is empty (nothing visible was met), after the warning");
  cmd->add_option("--float-output", o->float_output, "Also write the premultiplied float RGBA image");
  cmd->add_flag("--json", o->json, "Print counters and stage times as one JSON object");
}

}  // namespace

void add_render_command(CLI::App& app, Action& action) { add_render_command(app, action, RenderRunner{}); }

void add_render_command(CLI::App& app, Action& action, RenderRunner runner) {
  auto o = std::make_shared<RenderOptions>();
  CLI::App* cmd = app.add_subcommand("render", "Render a volume to a PNG");
  add_render_options(cmd, o.get());
  o->labels.add_render_options(*cmd);
  cmd->callback([o, cmd, &action, runner] {
    note_what_was_given(*cmd, o.get());
    action = [o, runner] { return run_render(*o, runner); };
  });
}

RenderRequest parse_render_request(std::vector<std::string> args) {
  CLI::App app{"dasray render"};
  auto o = std::make_shared<RenderOptions>();
  add_render_options(&app, o.get());
  std::reverse(args.begin(), args.end());  // CLI11 takes the arguments last first
  app.parse(args);
  note_what_was_given(app, o.get());
  prepare_params(*o);
  auto decide = [o](const RenderParams& start, const PreparedVolume& volume, const MedicalInfo* medical,
                    std::vector<std::string>* notes) {
    return decide_render(*o, start, volume, medical, [notes](const std::string& line) {
      if (notes) notes->push_back(line);
    });
  };
  return {o->params, o->tf, decide};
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
