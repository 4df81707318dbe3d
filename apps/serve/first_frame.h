#pragma once
// The first picture as a plain image: GET /api/first.jpg?size=WxH is the reduced (moving) frame
// of the all-defaults view at canvas WxH (device pixels), the one a page with no view in its URL
// asks for first. The page's boot script (index.html) loads it into an <img> while the HTML
// arrives, so the browser paints it with its first paint, before the page's modules have run
// (a frame on the WebSocket reaches the page only between the main thread's tasks).
#include <optional>
#include <string>

#include "frame_renderer.h"
#include "scan_store.h"

namespace dasray::serve {

// The view message of that frame for canvas "WxH" (clamped as any view's size); nothing when
// `size` is not "WxH" with two integers.
std::optional<ViewRequest> first_frame_view(const std::string& size, const ViewRequest& defaults);

// Whether `scan` opens in the all-defaults view: a scan with a label map opens in the fixed
// mode (the page decides), so it gets no first image and the page asks itself.
inline bool has_first_frame(const LoadedScan* scan) { return scan && !scan->labels; }

}  // namespace dasray::serve
