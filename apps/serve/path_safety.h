#pragma once
// The file picker's guard: every path a client names is resolved under --root, and anything
// that leaves it (../, an absolute path, a symlink pointing out) is refused.
#include <filesystem>
#include <string>
#include <vector>

namespace dasray::serve {

// The canonical path `relative` names under `root`. Throws dasray::Error(argument) with a
// one-line reason when it is absolute, empty, contains a NUL, or resolves (following
// symlinks) outside the canonical root. The file itself need not exist.
std::filesystem::path resolve_under_root(const std::filesystem::path& root, const std::string& relative);

struct ScanEntry {
  std::string path;  // relative to root, '/'-separated
  std::string kind;  // "file" (a volume file) or "dicom" (a folder holding .dcm files)
  std::uintmax_t bytes = 0;
};

// Volume files (.nii, .nii.gz, .nrrd, .nhdr, .mha, .mhd, .inv3, .dcm) and DICOM folders under
// `root`, at most `max_depth` folders down and `max_entries` long, sorted by path. Symlinks
// are listed only when they resolve inside root; unreadable folders are skipped.
std::vector<ScanEntry> list_scans(const std::filesystem::path& root, int max_depth = 4,
                                  std::size_t max_entries = 2000);

}  // namespace dasray::serve
