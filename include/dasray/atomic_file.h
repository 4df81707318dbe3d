#pragma once
// Write-then-rename, so that a failed or interrupted write never leaves a half-written file.
#include <filesystem>
#include <functional>
#include <ostream>

namespace dasray {

// Calls write(stream) on a temporary file beside `path`, then renames it over `path`.
// On any failure the temporary is removed and dasray::Error(io) names `path`.
void write_file_atomically(const std::filesystem::path& path,
                           const std::function<void(std::ostream&)>& write);

}  // namespace dasray
