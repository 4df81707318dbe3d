#pragma once
// The label-map options `dasray render` and `dasray slice` share: a label volume (on the scan's
// grid or its own, sampled by world position) and its colour table (include/dasray/label_map.h).
// Header-only, so every target that builds cmd_render.cpp (dasray, dasray-mpi, the Python
// module) gets it without a change to its source list.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <memory>
#include <string>

#include "dasray/error.h"
#include "dasray/io.h"
#include "dasray/label_map.h"
#include "dasray/render.h"

namespace dasray::cli {

// What a render draws once the labels are prepared: the scan's TF (or a transparent one with
// --labels-only) and the parameters pointing at the label surfaces, which `scene` keeps alive.
struct LabelRender {
  std::shared_ptr<const LabelScene> scene;
  RenderParams params;
  TransferFunction tf;
};

struct LabelOptions {
  std::string file;    // --labels
  std::string colors;  // --label-colors (empty: the default palette)
  bool only = false;   // --labels-only: hide the scan
  double smoothing_voxels = 1.0;
  double fill_opacity = 0.4;  // slices: the fill's opacity (outlines are opaque)

  void add_render_options(CLI::App& command);
  void add_slice_options(CLI::App& command);
  bool given() const { return !file.empty(); }
  // Reads the label volume (integer labels 0..65535; throws format naming the file otherwise).
  Volume load() const;
  LabelColors load_colors() const;
  // Without --labels: `params` and `tf` as they are. With it: the labels carried onto `scan`'s
  // grid by world position, their surfaces built, and a note on stderr saying what is drawn.
  LabelRender prepare(const Volume& scan, const RenderParams& params, const TransferFunction& tf, bool quiet) const;
};

inline void LabelOptions::add_render_options(CLI::App& command) {
  command.add_option("--labels", file,
                     "Label map (integer NIfTI/NRRD/MHD) drawn as smooth per-label surfaces inside the scan (fixed "
                     "mode); on the scan's grid or any other in the same patient space")
      ->check(CLI::ExistingFile);
  command.add_option("--label-colors", colors, "Label colours: ITK-SNAP label description or Slicer .ctbl/.txt table")
      ->check(CLI::ExistingFile);
  command.add_flag("--labels-only", only, "Draw the labels alone (the scan only places the camera)");
  command.add_option("--label-smoothing", smoothing_voxels,
                     "Gaussian sigma (voxels) of the label indicator the surfaces are drawn from")
      ->check(CLI::Range(0.25, 8.0));
}

inline void LabelOptions::add_slice_options(CLI::App& command) {
  command.add_option("--labels", file, "Label map drawn over the slice: translucent fill, opaque outlines")
      ->check(CLI::ExistingFile);
  command.add_option("--label-colors", colors, "Label colours: ITK-SNAP label description or Slicer .ctbl/.txt table")
      ->check(CLI::ExistingFile);
  command.add_option("--label-opacity", fill_opacity, "Opacity of the labels' fill (0..1)")->check(CLI::Range(0.0, 1.0));
}

inline Volume LabelOptions::load() const {
  const Volume labels = read_volume(file);
  check_label_values(labels, file);
  return labels;
}

inline LabelColors LabelOptions::load_colors() const { return colors.empty() ? LabelColors{} : read_label_colors(colors); }

inline LabelRender LabelOptions::prepare(const Volume& scan, const RenderParams& params, const TransferFunction& tf,
                                  bool quiet) const {
  if (!given()) {
    if (only) throw Error(ErrorKind::argument, "--labels-only needs --labels FILE");
    return {nullptr, params, tf};
  }
  auto scene = std::make_shared<const LabelScene>(labels_on_grid(load(), scan), load_colors(),
                                                  LabelSurfaceParams{smoothing_voxels});
  if (!quiet) {
    std::string drawn;
    for (const LabelSurface& s : scene->surfaces())
      drawn += (drawn.empty() ? "" : ", ") + std::to_string(s.style.label) + " " + s.style.name + " (" +
               std::to_string(s.voxels) + " voxels)";
    std::fprintf(stderr, "dasray: labels %s: %s\n", file.c_str(), drawn.empty() ? "none drawn" : drawn.c_str());
  }
  LabelRender out{scene, params, only ? transparent_transfer_function() : tf};
  out.params.labels = scene.get();
  return out;
}

}  // namespace dasray::cli
