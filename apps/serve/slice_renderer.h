#pragma once
// The slice panes' answers: a slice message becomes the library's reslice, window/level and
// label overlay (what `dasray slice` writes, pixel for pixel) as a PNG with a header saying
// where its pixels lie in the patient; an roi message becomes the statistics of a circle.
#include <string>

#include <nlohmann/json.hpp>

#include "scan_store.h"
#include "slice_protocol.h"

namespace dasray::serve {

// The binary message (pack_frame): header {"type":"slice", "seq", "plane", "width", "height",
// "pixel_mm", "origin", "right", "down", "axis", "position_mm", "index", "index_count",
// "position_range", "step_mm", "slab_mm", "slab_mode", "slab_planes", "window", "level",
// "labels", "format", "channels", "scan_id", "render_ms", "encode_ms", "queue_ms"}, then the PNG
// or the raw 8-bit pixels (1 channel grey, or 3 RGB with labels), rows top to bottom. Throws Error(argument) for a plane that misses the volume.
std::string render_slice(const LoadedScan& scan, const SliceRequest& request, double queue_ms);
// {"type":"roi", "seq", "count", "mean", "sd", "min", "max", "area_mm2", "units", "centre",
// "radius", "plane", "position_mm"}.
nlohmann::json roi_reply(const LoadedScan& scan, const SliceRequest& request);

}  // namespace dasray::serve
