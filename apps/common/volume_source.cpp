#include "volume_source.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "dasray/error.h"
#include "dasray/orientation.h"
#include "dasray/phantom.h"
#include "dasray/resample.h"

namespace dasray::cli {

void VolumeSource::add_options(CLI::App& command) {
  command.add_option("input", input,
                     "Volume: a DICOM folder or file, .nii .nii.gz .hdr, .inv3, .nrrd .nhdr .mhd .mha, or raw with "
                     "--dims/--type or a .json sidecar");
  command.add_option("--phantom", phantom, "Built-in volume instead of a file: shepp-logan, marschner-lobb, sphere");
  command.add_option("--resample", resample_dims, "Resample trilinearly to X,Y,Z voxels over the same box (e.g. 256,256,256)")
      ->delimiter(',')
      ->expected(3);
  command.add_option("--phantom-size", phantom_size, "Phantom edge length in voxels")->check(CLI::Range(2, 1024));
  command.add_option("--dims", raw_dims, "Raw input: X,Y,Z")->delimiter(',')->expected(3);
  command.add_option("--type", raw_type, "Raw input: uint8, uint16, int16 or float32");
  command.add_option("--spacing", raw_spacing, "Raw input: spacing in mm, X,Y,Z")->delimiter(',')->expected(3);
  command.add_option("--endian", raw_endian, "Raw input: little or big")->check(CLI::IsMember({"little", "big"}));
  command.add_option("--header-bytes", raw_header_bytes, "Raw input: bytes to skip before the voxels");
  command.add_option("--series", series_uid,
                     "DICOM input: SeriesInstanceUID to read (default: the series with the most slices; "
                     "'dasray info DIR' lists them)");
  command.add_flag("--allow-irregular-spacing", allow_irregular_spacing,
                   "DICOM input: accept non-uniform slice steps, missing slices or gantry tilt and resample to the "
                   "mean step (a warning says so) instead of refusing");
  command.add_option("--orientation", orientation,
                     "Set the voxel-to-patient axes: three letters naming where i, j, k point (RAS, LPS, LPI, ...; "
                     "DICOM/NIfTI/Slicer sense), for files whose header has none or a wrong one");
  command.add_option("--flip", flips, "Reverse an index axis in the patient frame: x, y or z (repeatable)")
      ->check(CLI::IsMember({"x", "y", "z"}));
}

namespace {

std::string lower_name(const std::filesystem::path& path) {
  std::string name = path.filename().string();
  for (char& c : name) c = static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
  return name;
}

// The first 64 KiB of a header file, lower-cased (enough for NRRD and MetaImage headers).
std::string header_head(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::string text(65536, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  text.resize(static_cast<std::size_t>(in.gcount()));
  for (char& c : text) c = static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
  return text;
}

}  // namespace

std::string VolumeSource::orientation_guess() const {
  constexpr const char* kGuess = "no orientation in header: assuming LPS, +z superior";
  if (!orientation.empty() || input.empty() || is_dicom()) return "";
  const std::string name = lower_name(input);
  if (name.ends_with(".inv3")) return "";  // InVesalius fixes its axes (read_inv3)
  if (name.ends_with(".nii") || name.ends_with(".nii.gz") || name.ends_with(".hdr")) return "";  // the reader warns
  if (name.ends_with(".nrrd") || name.ends_with(".nhdr"))
    return header_head(input).find("space directions") == std::string::npos ? kGuess : "";
  if (name.ends_with(".mhd") || name.ends_with(".mha")) {
    const std::string head = header_head(input);
    for (const char* key : {"transformmatrix", "orientation", "rotation", "directioncosines"})
      if (head.find(key) != std::string::npos) return "";
    return kGuess;
  }
  std::filesystem::path sidecar = input;
  sidecar += ".json";
  std::error_code ec;
  if (raw_dims.empty() && std::filesystem::is_regular_file(sidecar, ec) &&
      header_head(sidecar).find("\"direction\"") != std::string::npos)
    return "";
  return kGuess;
}

bool VolumeSource::is_dicom() const {
  if (input.empty()) return false;
  const std::filesystem::path path = input;
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) return true;
  std::string extension = path.extension().string(), name = path.filename().string();
  for (std::string* s : {&extension, &name})
    for (char& c : *s) c = static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
  if (extension == ".nii" || extension == ".hdr" || name.ends_with(".nii.gz") || extension == ".inv3") return false;
  if (extension == ".dcm" || extension == ".dicom") return true;
  return raw_dims.empty() && raw_type.empty() && looks_like_dicom(path);
}

Volume VolumeSource::load(MedicalInfo* info) const {
  Volume volume = load_as_stored(info);
  if (!orientation.empty()) set_orientation(volume, orientation);
  for (const std::string& axis : flips) flip_axis(volume, parse_axis(axis));
  if (resample_dims.empty()) return volume;
  for (std::int64_t n : resample_dims)
    if (n < 2 || n > 4096) throw Error(ErrorKind::argument, "--resample: each dim must be 2..4096");
  return resample(volume, {resample_dims[0], resample_dims[1], resample_dims[2]});
}

Volume VolumeSource::load_as_stored(MedicalInfo* info) const {
  if (input.empty() == phantom.empty())
    throw Error(ErrorKind::argument, "give either an input file or --phantom NAME (not both)");
  const bool dicom = is_dicom();
  if (!dicom && (!series_uid.empty() || allow_irregular_spacing))
    throw Error(ErrorKind::argument, std::string(series_uid.empty() ? "--allow-irregular-spacing" : "--series") +
                                         " applies to DICOM input only (a folder or a DICOM file), not " + describe());
  if (!phantom.empty()) return make_phantom(phantom, phantom_size);
  if (dicom) {
    DicomReadOptions options;
    options.series_uid = series_uid;
    options.allow_irregular_spacing = allow_irregular_spacing;
    MedicalInfo local;
    MedicalInfo& medical = info ? *info : local;
    Volume volume;
    try {
      volume = read_dicom(input, options, &medical);
    } catch (const Error& e) {
      // The library names its option; on the command line it is a flag.
      std::string message = e.what();
      if (const auto at = message.find("allow_irregular_spacing"); at != std::string::npos)
        message.replace(at, std::string("allow_irregular_spacing").size(), "--allow-irregular-spacing");
      throw Error(e.kind(), message);
    }
    for (const std::string& warning : medical.warnings) std::fprintf(stderr, "dasray: warning: %s\n", warning.c_str());
    return volume;
  }
  const std::string name = lower_name(input);
  const bool has_header = name.ends_with(".nrrd") || name.ends_with(".nhdr") || name.ends_with(".mhd") ||
                          name.ends_with(".mha") || name.ends_with(".nii") || name.ends_with(".nii.gz") ||
                          name.ends_with(".hdr") || name.ends_with(".inv3");
  if (has_header && (!raw_dims.empty() || !raw_type.empty() || !raw_spacing.empty() || raw_header_bytes != 0))
    throw Error(ErrorKind::argument, "--dims, --type, --spacing and --header-bytes apply to raw input only; " + input +
                                         " has a header that gives its layout");
  const bool nifti = name.ends_with(".nii") || name.ends_with(".nii.gz") || name.ends_with(".hdr");
  if (nifti || name.ends_with(".inv3")) {
    MedicalInfo local;
    MedicalInfo& medical = info ? *info : local;
    Volume volume = nifti ? read_nifti(input, &medical) : read_inv3(input, &medical);
    for (const std::string& warning : medical.warnings) std::fprintf(stderr, "dasray: warning: %s\n", warning.c_str());
    return volume;
  }
  std::optional<RawLayout> layout;
  if (!has_header && raw_dims.empty() && raw_type.empty()) {
    std::filesystem::path sidecar = input;
    sidecar += ".json";
    std::error_code ec;
    const std::string extension = std::filesystem::path(name).extension().string();
    if (std::filesystem::exists(input, ec) && !std::filesystem::is_regular_file(sidecar, ec) &&
        (extension == ".raw" || extension == ".dat" || extension == ".bin" || extension == ".vol" || extension == ".img"))
      throw Error(ErrorKind::argument, input + ": a raw volume needs --dims X,Y,Z and --type (uint8, uint16, int16 or "
                                               "float32), or a '" + sidecar.filename().string() + "' sidecar");
  }
  return read_volume(input, raw_layout());
}

std::optional<RawLayout> VolumeSource::raw_layout() const {
  if (raw_dims.empty() && raw_type.empty()) return std::nullopt;
  if (raw_dims.size() != 3 || raw_type.empty())
    throw Error(ErrorKind::argument, "a raw input needs both --dims X,Y,Z and --type");
  RawLayout l;
  l.dims = {raw_dims[0], raw_dims[1], raw_dims[2]};
  l.type = parse_scalar_type(raw_type);
  if (!raw_spacing.empty()) l.spacing_mm = {raw_spacing[0], raw_spacing[1], raw_spacing[2]};
  l.endian = raw_endian == "big" ? Endian::big : Endian::little;
  l.header_bytes = raw_header_bytes;
  return l;
}

}  // namespace dasray::cli
