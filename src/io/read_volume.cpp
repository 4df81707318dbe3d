#include "dasray/io.h"
#include "dasray/io_medical.h"
#include "io/header_text.h"

namespace dasray {

Volume read_volume(const std::filesystem::path& path, const std::optional<RawLayout>& raw_layout) {
  const std::string extension = io::to_lower(path.extension().string());
  const std::string name = io::to_lower(path.filename().string());
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) return read_dicom(path);
  if (extension == ".nii" || extension == ".hdr" || name.ends_with(".nii.gz")) return read_nifti(path);
  if (extension == ".inv3") return read_inv3(path);
  if (extension == ".dcm" || extension == ".dicom" || (!raw_layout && looks_like_dicom(path))) return read_dicom(path);
  if (extension == ".nrrd" || extension == ".nhdr") return read_nrrd(path);
  if (extension == ".mhd" || extension == ".mha") return read_metaimage(path);
  if (raw_layout) return read_raw(path, *raw_layout);
  std::filesystem::path sidecar = path;
  sidecar += ".json";
  if (std::filesystem::is_regular_file(sidecar, ec)) return read_raw(path, read_raw_sidecar(sidecar));
  // A missing file is the likelier mistake than a missing layout; say so first.
  if (!std::filesystem::exists(path, ec)) io::fail(ErrorKind::io, path, "cannot open (No such file or directory)");
  io::fail(ErrorKind::unsupported, path,
           "unknown volume format " + io::quoted(extension.empty() ? "(no extension)" : extension) +
               ", expected a DICOM folder or file, .nii, .nii.gz, .hdr, .inv3, .nrrd, .nhdr, .mhd, .mha, or a raw file with a layout or a '" + sidecar.filename().string() +
               "' sidecar");
}

}  // namespace dasray
