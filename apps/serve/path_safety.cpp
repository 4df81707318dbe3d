#include "path_safety.h"

#include <algorithm>
#include <system_error>

#include "dasray/error.h"

namespace dasray::serve {
namespace fs = std::filesystem;
namespace {

// Whether `path` is `root` or inside it, both canonical (compared element by element, so
// "/data2" is not inside "/data").
bool is_within(const fs::path& root, const fs::path& path) {
  auto r = root.begin(), p = path.begin();
  for (; r != root.end(); ++r, ++p) {
    if (r->empty()) continue;  // a trailing separator
    if (p == path.end() || *r != *p) return false;
  }
  return true;
}

bool has_volume_extension(const fs::path& p) {
  std::string name = p.filename().string();
  std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return std::tolower(c); });
  for (const char* ext : {".nii", ".nii.gz", ".nrrd", ".nhdr", ".mha", ".mhd", ".inv3"})
    if (name.size() > std::string(ext).size() && name.ends_with(ext)) return true;
  return false;
}

bool is_dicom_file(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext == ".dcm" || ext == ".dicom";
}

}  // namespace

fs::path resolve_under_root(const fs::path& root, const std::string& relative) {
  std::string shown = relative.substr(0, 200);  // echoed in the message: printable only
  for (char& c : shown)
    if (static_cast<unsigned char>(c) < 0x20) c = '?';
  auto refuse = [&](const std::string& why) {
    throw Error(ErrorKind::argument, "path '" + shown + "' refused: " + why);
  };
  if (relative.empty()) refuse("empty");
  if (relative.find('\0') != std::string::npos) refuse("contains a NUL byte");
  const fs::path rel(relative);
  if (rel.is_absolute() || rel.has_root_name() || rel.has_root_directory() || relative.front() == '/')
    refuse("absolute paths are not allowed (give a path relative to --root)");
  std::error_code ec;
  const fs::path canonical_root = fs::weakly_canonical(root, ec);
  if (ec) refuse("--root cannot be resolved");
  // weakly_canonical follows every symlink that exists and removes "..", so a link pointing
  // out of root, or enough "../", lands outside the prefix.
  const fs::path resolved = fs::weakly_canonical(canonical_root / rel, ec);
  if (ec) refuse("cannot be resolved");
  if (!is_within(canonical_root, resolved)) refuse("outside --root");
  return resolved;
}

std::vector<ScanEntry> list_scans(const fs::path& root, int max_depth, std::size_t max_entries) {
  std::vector<ScanEntry> out;
  std::error_code ec;
  const fs::path canonical_root = fs::weakly_canonical(root, ec);
  if (ec || !fs::is_directory(canonical_root, ec)) return out;
  fs::recursive_directory_iterator it(canonical_root, fs::directory_options::skip_permission_denied, ec), end;
  std::vector<fs::path> dicom_dirs;
  for (; !ec && it != end && out.size() < max_entries; it.increment(ec)) {
    if (it.depth() >= max_depth) it.disable_recursion_pending();
    const fs::path& p = it->path();
    const fs::path target = fs::weakly_canonical(p, ec);
    if (ec || !is_within(canonical_root, target)) {  // a symlink out of root: not listed, not entered
      ec.clear();
      if (it->is_directory(ec)) it.disable_recursion_pending();
      ec.clear();
      continue;
    }
    if (it->is_symlink(ec) && it->is_directory(ec)) it.disable_recursion_pending();  // no loops
    if (!it->is_regular_file(ec)) continue;
    const std::string rel = p.lexically_relative(canonical_root).generic_string();
    if (has_volume_extension(p)) {
      out.push_back({rel, "file", it->file_size(ec)});
    } else if (is_dicom_file(p)) {
      const fs::path dir = p.parent_path();
      if (std::find(dicom_dirs.begin(), dicom_dirs.end(), dir) == dicom_dirs.end()) {
        dicom_dirs.push_back(dir);
        const std::string rel_dir = dir.lexically_relative(canonical_root).generic_string();
        out.push_back({rel_dir.empty() ? "." : rel_dir, "dicom", 0});
      }
    }
    ec.clear();
  }
  std::sort(out.begin(), out.end(), [](const ScanEntry& a, const ScanEntry& b) { return a.path < b.path; });
  return out;
}

}  // namespace dasray::serve
