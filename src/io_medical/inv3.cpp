// InVesalius projects (.inv3): a gzip'd tar streamed with libarchive; main.plist parsed with
// tinyxml2 for dtype, shape [z, y, x], spacing and window; the raw matrix converted to a Volume.
#include <archive.h>
#include <archive_entry.h>
#include <tinyxml2.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include "dasray/io_medical.h"
#include "io_medical/scalar_fit.h"

namespace dasray {

namespace fs = std::filesystem;

namespace {

// libarchive's message, which may be NULL (a crash found by fuzz_inv3).
std::string archive_message(struct archive* a) {
  const char* message = archive_error_string(a);
  return message ? message : "unknown libarchive error";
}


struct ArchiveFree {
  void operator()(archive* a) const { archive_read_free(a); }
};

// What main.plist says about the image.
struct Project {
  std::string dtype;        // numpy name, e.g. "int16" (optional byte-order prefix)
  std::string matrix_file;  // e.g. "matrix.dat"
  Dims dims{};              // from shape [z, y, x]
  Vec3 spacing_mm{1, 1, 1};
  std::optional<WindowLevel> window;
  std::string modality, name, orientation;
};

// <dict><key>k</key><value/>...</dict>: the value element after key `key`, or null.
const tinyxml2::XMLElement* dict_value(const tinyxml2::XMLElement* dict, const char* key) {
  if (!dict) return nullptr;
  for (const tinyxml2::XMLElement* e = dict->FirstChildElement(); e; e = e->NextSiblingElement()) {
    if (std::strcmp(e->Name(), "key") == 0 && e->GetText() && std::strcmp(e->GetText(), key) == 0)
      return e->NextSiblingElement();
  }
  return nullptr;
}

std::optional<double> number(const tinyxml2::XMLElement* e) {
  if (!e || !e->GetText() || (std::strcmp(e->Name(), "integer") != 0 && std::strcmp(e->Name(), "real") != 0))
    return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(e->GetText(), &end);
  if (end == e->GetText() || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::string text(const tinyxml2::XMLElement* e) {
  return e && std::strcmp(e->Name(), "string") == 0 && e->GetText() ? e->GetText() : "";
}

std::vector<double> numbers(const tinyxml2::XMLElement* array, const std::string& where, const char* field) {
  if (!array || std::strcmp(array->Name(), "array") != 0)
    throw Error(ErrorKind::format, where + ": '" + field + "' is missing or not an array");
  std::vector<double> values;
  for (const tinyxml2::XMLElement* e = array->FirstChildElement(); e; e = e->NextSiblingElement()) {
    const auto v = number(e);
    if (!v) throw Error(ErrorKind::format, where + ": '" + field + "' holds a non-number");
    values.push_back(*v);
  }
  return values;
}

Project parse_plist(const std::string& xml, const std::string& where) {
  tinyxml2::XMLDocument doc;
  if (doc.Parse(xml.data(), xml.size()) != tinyxml2::XML_SUCCESS)
    throw Error(ErrorKind::format, where + ": not valid XML: " + std::string(doc.ErrorStr()));
  const tinyxml2::XMLElement* plist = doc.FirstChildElement("plist");
  const tinyxml2::XMLElement* root = plist ? plist->FirstChildElement("dict") : nullptr;
  if (!root) throw Error(ErrorKind::format, where + ": no <plist><dict> root");
  const tinyxml2::XMLElement* matrix = dict_value(root, "matrix");
  if (!matrix || std::strcmp(matrix->Name(), "dict") != 0) throw Error(ErrorKind::format, where + ": no 'matrix' dict");

  Project p;
  p.dtype = text(dict_value(matrix, "dtype"));
  p.matrix_file = text(dict_value(matrix, "filename"));
  if (p.dtype.empty()) throw Error(ErrorKind::format, where + ": 'matrix.dtype' is missing");
  if (p.matrix_file.empty()) throw Error(ErrorKind::format, where + ": 'matrix.filename' is missing");
  const auto shape = numbers(dict_value(matrix, "shape"), where, "matrix.shape");
  if (shape.size() != 3)
    throw Error(ErrorKind::format,
                where + ": 'matrix.shape' has " + std::to_string(shape.size()) + " values, expected 3 (z, y, x)");
  for (double v : shape)
    if (v < 1 || v != std::floor(v) || v > 1e9)
      throw Error(ErrorKind::format, where + ": 'matrix.shape' value " + std::to_string(v) + " is not a positive size");
  p.dims = {static_cast<std::int64_t>(shape[2]), static_cast<std::int64_t>(shape[1]),
            static_cast<std::int64_t>(shape[0])};
  const auto spacing = numbers(dict_value(root, "spacing"), where, "spacing");
  if (spacing.size() != 3)
    throw Error(ErrorKind::format, where + ": 'spacing' has " + std::to_string(spacing.size()) + " values, expected 3");
  for (double v : spacing)
    if (!(v > 0) || !std::isfinite(v))
      throw Error(ErrorKind::format, where + ": 'spacing' value " + std::to_string(v) + " is not a positive length");
  p.spacing_mm = {spacing[0], spacing[1], spacing[2]};
  const auto level = number(dict_value(root, "window_level"));
  const auto width = number(dict_value(root, "window_width"));
  if (level && width && *width > 0) p.window = WindowLevel{*level, *width};
  p.modality = text(dict_value(root, "modality"));
  p.name = text(dict_value(root, "name"));
  const tinyxml2::XMLElement* orientation = dict_value(root, "orientation");
  if (orientation && orientation->GetText()) p.orientation = orientation->GetText();
  return p;
}

// Reads the current entry's data (at most `limit` bytes, else throws).
std::vector<std::byte> read_entry(archive* a, std::size_t limit, const std::string& where) {
  std::vector<std::byte> data;
  std::byte chunk[1 << 16];
  for (;;) {
    const la_ssize_t n = archive_read_data(a, chunk, sizeof chunk);
    if (n < 0) throw Error(ErrorKind::format, where + ": corrupt or truncated archive: " + archive_message(a));
    if (n == 0) return data;
    if (data.size() + static_cast<std::size_t>(n) > limit)
      throw Error(ErrorKind::format, where + ": entry is larger than the " + std::to_string(limit) + " bytes expected");
    data.insert(data.end(), chunk, chunk + n);
  }
}

template <class Fn>
void visit_dtype(const std::string& dtype, const std::string& where, Fn&& fn) {
  if (dtype == "uint8") return fn(std::uint8_t{});
  if (dtype == "int8") return fn(std::int8_t{});
  if (dtype == "int16") return fn(std::int16_t{});
  if (dtype == "uint16") return fn(std::uint16_t{});
  if (dtype == "int32") return fn(std::int32_t{});
  if (dtype == "uint32") return fn(std::uint32_t{});
  if (dtype == "float32") return fn(float{});
  if (dtype == "float64") return fn(double{});
  throw Error(ErrorKind::unsupported, where + ": 'matrix.dtype' " + dtype +
                                          "; expected uint8, int8, int16, uint16, int32, uint32, float32 or float64");
}

Volume to_volume(const Project& p, std::vector<std::byte> raw, bool big_endian, std::vector<std::string>& warnings,
                 const std::string& where) {
  Volume volume;
  visit_dtype(p.dtype, where, [&](auto tag) {
    using T = decltype(tag);
    // The memory guard first: it also rejects shapes whose voxel count overflows (fuzz_inv3).
    try {
      checked_volume_bytes(p.dims, ScalarType::uint8);
    } catch (const Error& e) {
      throw Error(e.kind() == ErrorKind::memory ? ErrorKind::memory : ErrorKind::format, where + ": " + e.what());
    }
    const std::size_t count = static_cast<std::size_t>(p.dims.voxel_count());
    if (raw.size() != count * sizeof(T))
      throw Error(ErrorKind::format, where + ": '" + p.matrix_file + "' has " + std::to_string(raw.size()) +
                                         " bytes, shape " + std::to_string(p.dims.z) + " x " +
                                         std::to_string(p.dims.y) + " x " + std::to_string(p.dims.x) + " of " +
                                         p.dtype + " needs " + std::to_string(count * sizeof(T)));
    if (big_endian)
      for (std::size_t i = 0; i < raw.size(); i += sizeof(T))
        std::reverse(raw.begin() + i, raw.begin() + i + sizeof(T));
    std::vector<T> values(count);
    std::memcpy(values.data(), raw.data(), raw.size());
    raw = {};
    medical::ValueStats stats;
    medical::accumulate(stats, values.data(), count, {});
    if (stats.nonfinite > 0) {
      warnings.push_back(where + ": " + std::to_string(stats.nonfinite) + " NaN/inf voxels set to 0");
      stats.add(0);
    }
    std::optional<ScalarType> native;
    if constexpr (std::is_same_v<T, std::uint8_t> || std::is_same_v<T, std::int16_t> ||
                  std::is_same_v<T, std::uint16_t> || std::is_same_v<T, float>)
      native = scalar_type_of<T>();
    volume = Volume(p.dims, medical::fitting_type(stats, native), p.spacing_mm);
    medical::store(volume, 0, values.data(), count, {});
  });
  return volume;
}

}  // namespace

Volume read_inv3(const fs::path& path, MedicalInfo* info) {
  const std::string where = path.string();
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw Error(ErrorKind::io, where + ": no such file");
  std::unique_ptr<archive, ArchiveFree> a(archive_read_new());
  archive_read_support_filter_gzip(a.get());
  archive_read_support_format_tar(a.get());
  if (archive_read_open_filename(a.get(), path.c_str(), 1 << 16) != ARCHIVE_OK)
    throw Error(ErrorKind::format, where + ": not a readable gzip'd tar: " + archive_message(a.get()));

  // Stream the entries; main.plist comes first in InVesalius' files, but a matrix that comes
  // before it is kept until the plist says how to read it.
  std::optional<Project> project;
  std::optional<std::vector<std::byte>> matrix;
  std::string matrix_name;
  archive_entry* entry = nullptr;
  int status = ARCHIVE_OK;
  while (!(project && matrix) && (status = archive_read_next_header(a.get(), &entry)) == ARCHIVE_OK) {
    if (archive_entry_filetype(entry) != AE_IFREG) continue;
    const std::string base = fs::path(archive_entry_pathname(entry)).filename().string();
    if (base == "main.plist" && !project) {
      const auto bytes = read_entry(a.get(), 16u << 20, where + ": main.plist");
      project =
          parse_plist(std::string(reinterpret_cast<const char*>(bytes.data()), bytes.size()), where + ": main.plist");
      if (matrix && matrix_name != project->matrix_file) matrix.reset();
    } else if (!matrix && base == (project ? project->matrix_file : std::string("matrix.dat"))) {
      const std::size_t limit = std::min<std::size_t>(available_memory_bytes(), std::size_t{1} << 40);
      matrix = read_entry(a.get(), limit, where + ": " + base);
      matrix_name = base;
    }
  }
  if (status != ARCHIVE_OK && status != ARCHIVE_EOF)
    throw Error(ErrorKind::format, where + ": corrupt or truncated archive: " + archive_message(a.get()));
  if (!project) throw Error(ErrorKind::format, where + ": no main.plist in the archive (not an InVesalius project?)");
  if (!matrix) throw Error(ErrorKind::format, where + ": no '" + project->matrix_file + "' in the archive");

  std::string dtype = project->dtype;
  const bool big_endian = !dtype.empty() && dtype.front() == '>';
  if (!dtype.empty() && (dtype.front() == '<' || dtype.front() == '>' || dtype.front() == '=' || dtype.front() == '|'))
    dtype.erase(0, 1);
  project->dtype = dtype;
  std::vector<std::string> warnings;
  if (!project->orientation.empty() && project->orientation != "1" && project->orientation != "AXIAL")
    warnings.push_back(where + ": orientation '" + project->orientation + "' not axial: axes kept as for axial");
  Volume volume = to_volume(*project, std::move(*matrix), big_endian, warnings, where);
  // InVesalius keeps its slices as VTK reads them, bottom row first: j runs anterior. (Seen on
  // Cranium.inv3: the head rest behind the skull sits at j = 0, the face at large j.)
  volume.set_direction(Mat3::from_columns({1, 0, 0}, {0, -1, 0}, {0, 0, 1}));
  volume.update_range();
  if (info) {
    *info = {};
    info->modality = project->modality;
    info->description = project->name;
    info->default_window = project->window;
    info->warnings = std::move(warnings);
  }
  return volume;
}

}  // namespace dasray
