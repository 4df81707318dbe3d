// dasray slice: one plane (MPR) or thick slab of a volume to a grey PNG, in patient
// orientation with the radiological conventions (include/dasray/reslice.h).
#include <cmath>
#include <cstdio>
#include <memory>

#include <nlohmann/json.hpp>

#include "clip_options.h"
#include "commands.h"
#include "label_options.h"
#include "dasray/error.h"
#include "dasray/names.h"
#include "dasray/reslice.h"
#include "dasray/slice_stats.h"
#include "render_settings.h"
#include "volume_source.h"

namespace dasray::cli {
namespace {

struct SliceOptions {
  VolumeSource source;
  std::string plane = "axial";
  std::string normal;  // oblique: nx,ny,nz
  std::string filter = "trilinear";
  std::string slab_mode = "mip";
  std::string output = "dasray-slice.png";
  double position_mm = NAN;
  std::int64_t index = -1;
  bool has_index = false;
  double slab_mm = 0, pixel_mm = 0;
  double window = 0, level = 0;
  bool json = false;
  LabelOptions labels;  // --labels: an overlay with outlines
};

// --window/--level, else the rule the viewer's slice panes share (dasray/slice_stats.h).
WindowLevel choose_window(const SliceOptions& o, const Volume& v, const MedicalInfo& info) {
  if (o.window > 0) return {o.level, o.window};
  return default_slice_window(v, &info);
}

int run_slice(const SliceOptions& o) {
  if (o.has_index && !std::isnan(o.position_mm))
    throw Error(ErrorKind::argument, "--index and --position: give one of them");
  const SliceOrientation orientation = parse_slice_orientation(o.plane, "--plane");
  Vec3 normal{0, 0, 1};
  if (orientation == SliceOrientation::oblique) {
    if (o.normal.empty()) throw Error(ErrorKind::argument, "--plane oblique needs --normal nx,ny,nz");
    const auto n = parse_number_list(o.normal, 3, "--normal", "three numbers nx,ny,nz (LPS)");
    normal = {n[0], n[1], n[2]};
  } else if (!o.normal.empty()) {
    throw Error(ErrorKind::argument, "--normal applies to --plane oblique only");
  }
  MedicalInfo info;
  const Volume volume = o.source.load(&info);
  SlicePlane plane = make_plane(orientation, 0.0, normal);
  const double position = o.has_index ? plane_position_of_index(volume, plane, o.index)
                          : std::isnan(o.position_mm) ? plane_position_of_centre(volume, plane)
                                                      : o.position_mm;
  plane = make_plane(orientation, position, normal);
  ResliceParams params;
  params.pixel_mm = o.pixel_mm;
  params.filter = parse_filter(o.filter, "--filter");
  params.slab_mm = o.slab_mm;
  params.slab_mode = parse_slab_mode(o.slab_mode, "--slab-mode");
  const SliceImage slice = reslice(volume, plane, params);
  const WindowLevel wl = choose_window(o, volume, info);
  const Image8 grey = window_level(slice, wl.width, wl.center);
  write_png(o.output, o.labels.given() ? overlay_labels(grey, slice, o.labels.load(), o.labels.load_colors(),
                                                        o.labels.fill_opacity)
                                       : grey);
  if (o.json) {
    const nlohmann::json j = {{"output", o.output},
                              {"plane", o.plane},
                              {"position_mm", position},
                              {"width", slice.width},
                              {"height", slice.height},
                              {"pixel_mm", slice.pixel_mm},
                              {"slab_planes", slice.slab_planes},
                              {"window", wl.width},
                              {"level", wl.center},
                              {"normal", {plane.normal().x, plane.normal().y, plane.normal().z}}};
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    std::printf("%s -> %s (%s at %.2f mm, %dx%d, %.3f mm pixels, %d plane%s, window %g level %g)\n",
                o.source.describe().c_str(), o.output.c_str(), o.plane.c_str(), position, slice.width, slice.height,
                slice.pixel_mm, slice.slab_planes, slice.slab_planes == 1 ? "" : "s", wl.width, wl.center);
  }
  return 0;
}

}  // namespace

void add_slice_command(CLI::App& app, Action& action) {
  auto o = std::make_shared<SliceOptions>();
  CLI::App* cmd = app.add_subcommand(
      "slice", "Write one slice (MPR) or thick slab as a grey PNG: axial from the feet, coronal from the front, "
               "sagittal from the patient's left (patient's right on the image left)");
  o->source.add_options(*cmd);
  cmd->add_option("--plane", o->plane, "axial, coronal, sagittal or oblique (with --normal)")
      ->check(CLI::IsMember(slice_orientation_names()));
  cmd->add_option("--position", o->position_mm,
                  "Plane position in world mm: the S coordinate (axial), P (coronal), L (sagittal), or along the "
                  "normal (oblique); default: the volume's centre");
  cmd->add_option("--index", o->index, "Plane through voxel index K along the volume axis nearest the normal")
      ->each([o](const std::string&) { o->has_index = true; });
  cmd->add_option("--normal", o->normal, "Oblique plane normal nx,ny,nz in world LPS");
  cmd->add_option("--slab", o->slab_mm, "Slab thickness in mm (0 = thin slice)")->check(CLI::Range(0.0, 10000.0));
  cmd->add_option("--slab-mode", o->slab_mode, "Slab projection: mip, minip or mean")
      ->check(CLI::IsMember(slab_mode_names()));
  cmd->add_option("--pixel", o->pixel_mm, "Pixel size in mm (default: the in-plane voxel spacing)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--filter", o->filter, "Interpolation: trilinear or nearest")
      ->check(CLI::IsMember(filter_names()));
  cmd->add_option("--window", o->window, "Window width (data units); default: the file's, else W400/L40 for CT")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--level", o->level, "Window centre (data units)");
  cmd->add_option("-o,--output", o->output, "Output PNG (8-bit grey)");
  cmd->add_flag("--json", o->json, "Print the slice geometry as JSON");
  o->labels.add_slice_options(*cmd);
  cmd->callback([o, &action] { action = [o] { return run_slice(*o); }; });
}

}  // namespace dasray::cli
