#pragma once
// The WebSocket messages between the page and the server, parsed and checked in one place.
//
// page -> server (text, JSON):
//   {"type":"view", "seq":N, "moving":bool, "width":W, "height":H,
//    "camera":{"azimuth":deg, "elevation":deg, "zoom":z, "pan":[x,y], "ortho":bool},
//    "mode":"das"|"das-iso"|"fixed"|"mip", "preset":"ct-bone"|..., "window":W, "level":L,
//    "tf":[[value, r, g, b, opacity], ...], "iso":T|null, "d1":..., "d2":..., "step":...,
//    "distance":"none"|"step"|"f1".."f4", "crop":[x0,x1,y0,y1,z0,z1]|null, "clip":[nx,ny,nz,d]|null}
//   {"type":"open", "path":"relative/to/root"}
// Every field but "type" has a default; unknown fields are ignored. Sizes are clamped to
// [kMinSide, kMaxSide]; wrong types, unknown modes or presets, bad numbers -> Error(argument).
//
// server -> page: binary frames = uint32 little-endian header length, the header JSON
// (frame_header), then the JPEG or PNG bytes; text messages for errors and scan changes.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "dasray/render.h"
#include "dasray/transfer_function.h"
#include "dasray/volume.h"

namespace dasray::serve {

inline constexpr int kMinSide = 16;
inline constexpr int kMaxSide = 2048;
inline constexpr std::size_t kMaxMessageBytes = 256 * 1024;
inline constexpr std::size_t kMaxTfPoints = 256;

struct ViewRequest {
  std::int64_t seq = 0;
  bool moving = false;
  int width = 512, height = 512;  // the canvas (clamped); a moving frame renders smaller
  CameraParams camera;
  std::string mode = "das";
  std::string preset;                  // empty: the scan's default
  std::optional<double> window, level; // remap the preset to this window (HU)
  std::vector<TfPoint> tf;             // non-empty: overrides preset and window
  std::optional<double> isovalue;
  float d1 = 0.25f, d2 = 2.0f;
  double step = 0.5;  // fixed and mip modes
  std::string distance = "none";
  std::optional<CropBox> crop;
  std::optional<ClipPlane> clip;
};

struct OpenRequest {
  std::string path;
};

struct ClientMessage {
  std::string type;  // "view" or "open"
  ViewRequest view;
  OpenRequest open;
};

// Parses one message; throws Error(argument) with a one-line reason on malformed JSON, a
// message over kMaxMessageBytes, an unknown type, or a bad field.
ClientMessage parse_client_message(const std::string& text);

// The render parameters and transfer function a view asks for, on `volume` (presets such as
// gray adapt to its range). Threads 0 (all cores); the caller sets the size and cancel flag.
RenderParams render_params_for(const ViewRequest& view);
TransferFunction transfer_function_for(const ViewRequest& view, const Volume& volume, const std::string& default_preset);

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
