#pragma once
// The WebSocket messages between the page and the server, parsed and checked in one place.
//
// page -> server (text, JSON):
//   {"type":"view", "seq":N, "moving":bool, "width":W, "height":H,
//    "camera":{"azimuth":deg, "elevation":deg, "zoom":z, "pan":[x,y], "ortho":bool,
//              "centre":[x,y,z]|null (orbit about this world point, LPS mm, at the volume's framing)},
//    "mode":"das"|"fixed"|... (kRenderModeNames), "preset":"ct-bone"|"CT-AAA"|... (the TF presets
//    and the clinical set, volume_property.h: those bring their shading and gradient opacity),
//    "window":W, "level":L, "tf":[[value, r, g, b, opacity], ...],
//    "gradient_opacity":[[magnitude per mm, opacity], ...]|null (null: the preset's; [] none),
//    "iso":T|null, "d1":..., "d2":..., "step":...,
//    "distance":"none"|"step"|"f1".."f4" (kDistanceFunctionNames), "crop":[x0,x1,y0,y1,z0,z1]|null, "clip":[nx,ny,nz,d]|null,
//    "preintegrate":bool (fixed and das: --preintegrate), "das_rule":"paper"|"bounded" (--das-rule),
//    "das_tolerance":t in [1e-6, 1] (--das-tolerance, the bounded rule's), "filter":"trilinear"|"nearest"|"cubic"|null
//    (--filter; null: the clinical preset's interpolation, else trilinear)}
//   Combinations the library refuses (cubic with the bounded rule, pre-integration with a gradient
//   opacity curve, ...) are refused by render() and come back as its one-line error.
//   {"type":"open", "path":"relative/to/root", "labels":bool}: labels true opens the file as the
//    current scan's label map (as --labels does) instead of a new scan
//   {"type":"pick", ...the view fields..., "x":px, "y":py}: the world point pixel (x, y) of that
//    view shows, by its mode's rule (dasray/surface_pick.h: the first hit, the depth of opacity
//    0.5, the MIP's maximum), on that pixel's ray alone -> {"type":"pick", "seq", "hit",
//    "point":[x,y,z], "depth_mm", "isovalue", "rule"}
//   {"type":"slice", ...} and {"type":"roi", ...}: the slice panes (slice_protocol.h)
//   {"type":"orient", "code":"RAS"|null, "flips":["x", ...]}: set or correct the scan's
//    voxel-to-patient axes (`--orientation` and `--flip`, dasray/orientation.h), for files without
//    them; code null keeps the current direction, flips apply after it, in order
// Every field but "type" has a default; unknown fields are ignored. Sizes are clamped to
// [kMinSide, kMaxSide] (a view's canvas scaled down whole, keeping its aspect); wrong types, unknown modes or presets, bad numbers -> Error(argument).
//
// server -> page: binary frames = uint32 little-endian header length, the header JSON
// (frame_header), then the JPEG or PNG bytes; text messages for errors and scan changes.
// The first picture is not sent on the socket: the page's boot script loads it as an image
// (GET /api/first.jpg, first_frame.h).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "dasray/render.h"
#include "dasray/view_presets.h"
#include "dasray/transfer_function.h"
#include "dasray/volume.h"
#include "slice_protocol.h"

namespace dasray::serve {

inline constexpr int kMinSide = 16;
inline constexpr int kMaxSide = 2048;
inline constexpr std::size_t kMaxMessageBytes = 256 * 1024;
inline constexpr std::size_t kMaxTfPoints = 256;
// The ranges a view's DAS steps (voxels) and fixed step (voxels) are checked against; /api/info
// sends them with kMinSide, kMaxSide and kMaxTfPoints so the page asks, rather than copies.
inline constexpr double kMinDasStep = 0.01, kMaxDasStep = 64;
inline constexpr double kMinStep = 0.05, kMaxStep = 8;
inline constexpr double kMinZoom = 0.05, kMaxZoom = 50;
inline constexpr double kMinDasTolerance = 1e-6, kMaxDasTolerance = 1;  // the CLI's --das-tolerance range

struct ViewRequest {
  std::int64_t seq = 0;
  bool moving = false;
  int width = 512, height = 512;  // the canvas (clamped); a moving frame renders smaller
  CameraParams camera;
  std::string mode = "das";  // a name of dasray/names.h's kRenderModeNames
  std::string preset;                  // empty: the scan's default
  std::optional<double> window, level; // remap the preset to this window (HU)
  std::vector<TfPoint> tf;             // non-empty: overrides preset and window
  std::optional<double> isovalue;
  float d1 = DasParams{}.d1, d2 = DasParams{}.d2;  // the library's defaults (render.h)
  double step = RenderParams{}.step_voxels;        // fixed and mip modes
  std::string distance = "none";                   // a name of kDistanceFunctionNames
  bool preintegrate = false;                       // fixed and das (render.h)
  std::string das_rule = "paper";                  // das_rule.h's names
  // The bounded rule's: DasParams' default as typed (a double, so /api/info sends 0.001, not the
  // float's 0.0010000000475; serve_protocol_test checks it casts to the library's).
  double das_tolerance = 0.001;
  std::string filter;  // a name of kFilterNames; empty: the clinical preset's, else trilinear
  std::optional<CropBox> crop;
  std::optional<ClipPlane> clip;
  std::optional<Vec3> orbit_centre;  // camera "centre": null, the volume's centre
  // Overrides the preset's (or custom TF's) gradient-magnitude opacity; empty vector: none.
  std::optional<std::vector<GradientOpacityPoint>> gradient_opacity;
  LabelView labels;  // the label map's surfaces (fixed mode), when the server has one
};

struct OpenRequest {
  std::string path;
  bool labels = false;  // the file is a label map for the current scan
};

struct PickRequest {
  int x = 0, y = 0;  // a pixel of the view's image (checked against its size)
};

struct OrientRequest {
  std::string code;                // empty: keep the direction
  std::vector<std::string> flips;  // "x", "y", "z"
};

struct ClientMessage {
  std::string type;  // "view", "open", "slice", "roi", "orient" or "pick"
  ViewRequest view;  // "view" and "pick"
  PickRequest pick;
  OpenRequest open;
  SliceRequest slice;  // "slice" and "roi"
  OrientRequest orient;
};

// Parses one message; a field the message leaves out takes its value from `defaults` (the
// server's, `dasray serve --mode ...`). Throws Error(argument) with a one-line reason on
// malformed JSON, a message over kMaxMessageBytes, an unknown type, or a bad field.
ClientMessage parse_client_message(const std::string& text, const ViewRequest& defaults = {});

// What the page asks the server for instead of copying constants (/api/info): the defaults of
// a view ("defaults": mode, d1, d2, step, distance, preintegrate, das_rule, das_tolerance, width, height), the limits the protocol
// checks ("limits"), the names of modes, distance functions, DAS rules and filters, and the standard views.
nlohmann::json protocol_info(const ViewRequest& defaults);

// The render parameters and transfer function a view asks for, on `volume` (presets such as
// gray adapt to its range). Threads 0 (all cores); the caller sets the size and cancel flag.
// The clinical preset's shading and interpolation when the view names one. The camera orbits
// the view's centre only with camera_for (it needs the volume's framing).
RenderParams render_params_for(const ViewRequest& view);
// render_params_for with the camera fitted to `volume`: about the orbit centre when there is one,
// at the volume's bounding radius (so the zoom stays what it was).
RenderParams render_params_for(const ViewRequest& view, const Volume& volume);
TransferFunction transfer_function_for(const ViewRequest& view, const Volume& volume, const std::string& default_preset);

// Whether `name` is one of the clinical presets (volume_property.h) rather than a TF preset.
bool is_clinical_preset(const std::string& name);

// The preset remapped so that its value range [lo, hi] spans level -+ window/2.
TransferFunction remap_to_window(const TransferFunction& tf, double level, double window);

// What a frame message's header carries.
struct FrameInfo {
  std::int64_t seq = 0;
  bool moving = false;
  int width = 0, height = 0;              // pixels of the encoded image
  int canvas_width = 0, canvas_height = 0;
  std::string format;                     // "jpeg" or "png"
  int scan_id = 0;
  double encode_ms = 0, queue_ms = 0;
  RenderStats stats;
};
nlohmann::json frame_header(const FrameInfo& info);
// The binary message: 4-byte little-endian header length, header JSON, image bytes.
std::string pack_frame(const nlohmann::json& header, const std::vector<std::uint8_t>& image);
std::string error_message(std::int64_t seq, const std::string& message);

}  // namespace dasray::serve
