#include "dasray/io.h"
#include "io/header_text.h"

namespace dasray {

Volume read_volume(const std::filesystem::path& path, const std::optional<RawLayout>& raw_layout) {
  const std::string extension = io::to_lower(path.extension().string());
  if (extension == ".nrrd" || extension == ".nhdr") return read_nrrd(path);
  if (extension == ".mhd" || extension == ".mha") return read_metaimage(path);
  if (raw_layout) return read_raw(path, *raw_layout);
  std::filesystem::path sidecar = path;
  sidecar += ".json";
  std::error_code ec;
  if (std::filesystem::is_regular_file(sidecar, ec)) return read_raw(path, read_raw_sidecar(sidecar));
  // A missing file is the likelier mistake than a missing layout; say so first.
  if (!std::filesystem::exists(path, ec)) io::fail(ErrorKind::io, path, "cannot open (No such file or directory)");
  io::fail(ErrorKind::unsupported, path,
           "unknown volume format " + io::quoted(extension.empty() ? "(no extension)" : extension) +
               ", expected .nrrd, .nhdr, .mhd, .mha, or a raw file with a layout or a '" + sidecar.filename().string() +
               "' sidecar");
}

}  // namespace dasray
