#pragma once
// A good first picture of any scan with no options: which transfer function and isovalue to
// use (from what the file says, else from the histogram), where to put the camera (fit to what
// the transfer function makes visible), and why a render came out empty. The CLI and the
// viewer both call these, so the rules live in one place (docs/FIRST_PICTURE.md states them).
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "dasray/camera.h"
#include "dasray/io_medical.h"
#include "dasray/macrocell_grid.h"
#include "dasray/render.h"
#include "dasray/transfer_function.h"
#include "dasray/volume.h"

namespace dasray {

// Robust value statistics: a 4096-bin histogram over [min, max], the background/foreground
// split by Otsu's method, and percentiles of the voxels above the split (the foreground).
struct ValueStats {
  double min = 0, max = 0;
  double split = 0;  // Otsu threshold, data units: voxels above it are the foreground
  double fg_p01 = 0, fg_p50 = 0, fg_p995 = 0, fg_p999 = 0, fg_p9999 = 0;
  double foreground_fraction = 0;
};
ValueStats value_stats(const Volume& volume);

// The class of data a rule can tell from the header and the range.
enum class ScanKind { ct_hu, ct_other, mr, unknown };

// What the reader said about the scan (MedicalInfo), or nothing (a phantom, a raw file).
struct FirstPicture {
  ScanKind kind = ScanKind::unknown;
  std::string preset;       // a make_preset name, or "dicom-window"
  TransferFunction tf;
  double isovalue = std::numeric_limits<double>::quiet_NaN();  // NaN: the TF's first opaque value
  std::string reason;       // one line: "CT in HU: preset ct-bone"
};

// CT in HU (DICOM/inv3 modality CT or no modality, range reaching -900 and 300) keeps the CT
// presets (ct-bone; MIP: the percentile window gray-mip). MR (modality MR, or a description
// naming an MR sequence) gets mr-default, or the header's display window when there is one,
// and mr-mip for MIP. Anything else gets the percentile gray / gray-mip. Iso modes of non-HU
// data take the Otsu split as the isovalue.
FirstPicture choose_first_picture(const Volume& volume, const MedicalInfo* info, RenderMode mode);
// The preset name alone (the viewer's default).
std::string default_preset_name(const Volume& volume, const MedicalInfo* info = nullptr);

// Percentile presets for data without physical units (mr-default, mr-mip, gray, gray-mip):
// make_preset calls this for those names. Returns nullopt for another name.
std::optional<TransferFunction> make_percentile_preset(std::string_view name, const Volume& volume);
std::vector<std::string> percentile_preset_names();
// A light-coloured ramp preset between lo and hi (the shape of the percentile presets).
TransferFunction make_ramp_preset(double lo, double hi, float max_opacity, std::string name);

// --- framing ---------------------------------------------------------------------------------
// The index-space box of the voxels visible under `tf` and `mode` (composite: opacity >= 10 % of
// the TF's largest; iso modes: above `isovalue`; MIP: above 4 % of the window), inside the crop
// box. Only voxels of the macrocells the occupancy marks are read. Ignores the 0.1 % outermost
// visible voxels on each axis, so a speck of noise does not stretch the box. nullopt when
// nothing is visible.
// With `points`, also a sample of the visible voxels inside that box (index space, at most about
// `max_points`), for fitting the camera to the object's silhouette rather than its box.
std::optional<Box> visible_index_box(const Volume& volume, const MacrocellGrid& cells, const TransferFunction& tf,
                                     RenderMode mode, double isovalue, const std::optional<CropBox>& crop,
                                     std::vector<Vec3>* points = nullptr, std::size_t max_points = 200000);
// The crop box alone in index space (the whole volume without one).
Box crop_index_box(const Volume& volume, const std::optional<CropBox>& crop);
// `params` with fit_center/fit_radius set so that `index_box` of `volume` spans `fill` of the
// frame's limiting side from that view.
CameraParams fit_camera_to_box(const CameraParams& params, const Volume& volume, const Box& index_box, int width,
                               int height, double fill = 0.8);
// The same for a set of index-space points (each voxel taken as its centre +- half a voxel):
// the farthest point's projection spans `fill` of the half frame. Empty `points`: unchanged.
CameraParams fit_camera_to_points(const CameraParams& params, const Volume& volume, const std::vector<Vec3>& points,
                                  int width, int height, double fill = 0.8);
// When one world extent of the volume is under a quarter of the next larger one, the view
// along that axis (from above for a thin z, from the left for a thin x); else the default
// anterior view. `why` gets a one-line reason when the view changes.
CameraParams default_view_for_shape(const Volume& volume, CameraParams params, std::string* why);
// True for a volume under 8 voxels along some axis (the 3-slice forearm scout): its gradients
// are meaningless, so the default picture is emission only. `why` gets the line to print.
bool too_few_slices_to_shade(const Volume& volume, std::string* why);

// --- empty renders ---------------------------------------------------------------------------
// True when no pixel of `image` received any opacity.
bool image_is_empty(const ImageF& image);
// The likeliest reason a render composited nothing (crop or clip removing the volume, the
// isovalue or the TF's opaque range outside the data range), with the data range.
std::string empty_render_reason(const Volume& volume, const TransferFunction& tf, const RenderParams& params,
                                double isovalue_used);

// A number for a message: integers without a fraction ("50", not "50.000000"), else %g.
std::string number_text(double value);

}  // namespace dasray
