#pragma once
// The page's files (web/), compiled into the binary by cmake/embed_assets.cmake, so the
// server needs no npm or install step at run time.
#include <cstddef>
#include <string_view>

namespace dasray::serve {

struct Asset {
  std::string_view path;          // "/index.html", "/app.js", ...
  std::string_view content_type;
  std::string_view bytes;
};

// The asset served at `path`, or nullptr.
const Asset* find_asset(std::string_view path);

}  // namespace dasray::serve
