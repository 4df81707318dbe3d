// DICOM: a series decoded by GDCM in a guarded child (dicom_decode.cpp), ordered by position
// here, its spacing checked, and its pixels converted (rescale, MONOCHROME1) into one Volume in
// patient LPS space.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <sstream>

#include "io_medical/dicom_internal.h"
#include "io_medical/scalar_fit.h"

namespace dasray {

namespace fs = std::filesystem;
using namespace dicom_detail;

namespace {

struct Slice {
  std::size_t file = 0;
  std::int64_t frame = 0;
  Vec3 position;
  double along = 0;  // position projected on the slice normal, mm
};

bool near(Vec3 a, Vec3 b, double tolerance) { return length(a - b) <= tolerance; }

// Every file must share the first file's grid, pixel format and orientation.
void check_consistent(const std::vector<FileImage>& files, const std::string& where) {
  const FileImage& a = files.front();
  for (const FileImage& b : files) {
    const auto fail = [&](const std::string& field, const std::string& found, const std::string& expected) {
      throw Error(ErrorKind::format, where + ": mixed series: '" + b.path + "' has " + field + " " + found + ", '" +
                                         a.path + "' has " + expected);
    };
    if (b.columns != a.columns || b.rows != a.rows)
      fail("Columns x Rows", std::to_string(b.columns) + "x" + std::to_string(b.rows),
           std::to_string(a.columns) + "x" + std::to_string(a.rows));
    if (b.scalar != a.scalar || b.bits_stored != a.bits_stored)
      fail("pixel format", std::to_string(b.bits_stored) + " bits stored", std::to_string(a.bits_stored));
    if (b.monochrome1 != a.monochrome1)
      fail("PhotometricInterpretation", b.monochrome1 ? "MONOCHROME1" : "MONOCHROME2",
           a.monochrome1 ? "MONOCHROME1" : "MONOCHROME2");
    if (!near(b.row_dir, a.row_dir, 1e-3) || !near(b.col_dir, a.col_dir, 1e-3))
      fail("ImageOrientationPatient", "different", "another");
    if (std::abs(b.spacing_x - a.spacing_x) > 1e-4 * a.spacing_x ||
        std::abs(b.spacing_y - a.spacing_y) > 1e-4 * a.spacing_y)
      fail("PixelSpacing", std::to_string(b.spacing_y) + "\\" + std::to_string(b.spacing_x),
           std::to_string(a.spacing_y) + "\\" + std::to_string(a.spacing_x));
  }
  if (files.size() > 1) {
    for (const FileImage& f : files)
      if (!f.has_position)
        throw Error(ErrorKind::format,
                    where + ": " + f.path + " has no ImagePositionPatient (0020,0032): cannot order the slices");
  }
}

std::string mm(double v) {
  std::ostringstream out;
  out.precision(6);
  out << v << " mm";
  return out.str();
}

// Slices of every frame of every file, sorted along `normal`.
std::vector<Slice> sorted_slices(const std::vector<FileImage>& files, Vec3 normal) {
  std::vector<Slice> slices;
  for (std::size_t i = 0; i < files.size(); ++i) {
    const FileImage& f = files[i];
    for (std::int64_t k = 0; k < f.frames; ++k) {
      const Vec3 p = !f.frame_positions.empty() ? f.frame_positions[static_cast<std::size_t>(k)]
                                                : f.origin + normal * (static_cast<double>(k) * f.spacing_z);
      slices.push_back({i, k, p, dot(p, normal)});
    }
  }
  std::stable_sort(slices.begin(), slices.end(), [](const Slice& a, const Slice& b) { return a.along < b.along; });
  return slices;
}

// The slice step along the normal; throws (or warns, per options) on duplicates, gaps,
// uneven steps and gantry tilt.
double slice_step(const std::vector<Slice>& slices, const std::vector<FileImage>& files, Vec3 normal,
                  const DicomReadOptions& options, const std::string& where, std::vector<std::string>& warnings) {
  if (slices.size() < 2) {
    const double z = files.front().spacing_z;
    return std::isfinite(z) && z > 0 ? z : 1.0;
  }
  const auto name = [&](const Slice& s) {
    const FileImage& f = files[s.file];
    return "'" + fs::path(f.path).filename().string() + "'" + (f.frames > 1 ? " frame " + std::to_string(s.frame) : "");
  };
  std::vector<double> steps;
  for (std::size_t i = 1; i < slices.size(); ++i) {
    const double step = slices[i].along - slices[i - 1].along;
    if (step < 1e-3)
      throw Error(ErrorKind::format, where + ": duplicate slice position " + mm(slices[i].along) +
                                         " along the normal: " + name(slices[i - 1]) + " and " + name(slices[i]) +
                                         " (several echoes, phases or acquisitions in one series?)");
    steps.push_back(step);
  }
  std::vector<double> sorted = steps;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2), sorted.end());
  const double median = sorted[sorted.size() / 2];
  const double tolerance = std::max(0.01, 0.01 * median);
  const double mean = (slices.back().along - slices.front().along) / static_cast<double>(steps.size());

  std::string problem;
  for (std::size_t i = 0; i < steps.size() && problem.empty(); ++i) {
    const double ratio = std::round(steps[i] / median);
    const std::string between = " between " + name(slices[i]) + " (" + mm(slices[i].along) + ") and " +
                                name(slices[i + 1]) + " (" + mm(slices[i + 1].along) + ")";
    if (ratio >= 2 && std::abs(steps[i] - ratio * median) <= tolerance * ratio)
      problem = std::to_string(static_cast<int>(ratio) - 1) + " missing slice(s): a gap of " + mm(steps[i]) + between +
                " where the series steps " + mm(median);
    else if (std::abs(steps[i] - median) > tolerance)
      problem = "non-uniform slice spacing: a step of " + mm(steps[i]) + between + ", most steps are " + mm(median);
  }
  // Positions must advance along the normal; a sideways drift is gantry tilt (a sheared grid).
  const Vec3 travel = slices.back().position - slices.front().position;
  const double sideways = length(travel - normal * dot(travel, normal));
  if (problem.empty() && sideways > 0.01 + 0.01 * std::abs(dot(travel, normal)))
    problem = "slice positions drift " + mm(sideways) + " sideways from the slice normal (gantry tilt?)";
  if (!problem.empty()) {
    if (!options.allow_irregular_spacing)
      throw Error(ErrorKind::format, where + ": " + problem + " (allow_irregular_spacing reads it with the mean step)");
    warnings.push_back(problem + "; using the mean step " + mm(mean));
  }
  return mean;
}

std::optional<ScalarType> native_type(gdcm::PixelFormat::ScalarType t) {
  switch (t) {
    case gdcm::PixelFormat::UINT8:
      return ScalarType::uint8;
    case gdcm::PixelFormat::UINT16:
      return ScalarType::uint16;
    case gdcm::PixelFormat::INT16:
      return ScalarType::int16;
    default:
      return std::nullopt;
  }
}

template <class Fn>
void visit_pixels(gdcm::PixelFormat::ScalarType t, Fn&& fn) {
  switch (t) {
    case gdcm::PixelFormat::UINT8:
      return fn(std::uint8_t{});
    case gdcm::PixelFormat::INT8:
      return fn(std::int8_t{});
    case gdcm::PixelFormat::UINT16:
      return fn(std::uint16_t{});
    case gdcm::PixelFormat::INT16:
      return fn(std::int16_t{});
    case gdcm::PixelFormat::UINT32:
      return fn(std::uint32_t{});
    case gdcm::PixelFormat::INT32:
      return fn(std::int32_t{});
    default:
      throw Error(ErrorKind::unsupported, "DICOM pixel format not supported");
  }
}

// Modality rescale, then MONOCHROME1 mirrored within the rescaled range of the stored bits.
medical::Rescale rescale_of(const FileImage& f, std::vector<std::string>& warnings) {
  medical::Rescale r;
  if (std::isfinite(f.slope) && f.slope != 0) {
    r.slope = f.slope;
  } else {
    warnings.push_back(f.path + ": RescaleSlope " + std::to_string(f.slope) + " ignored, using 1");
  }
  r.intercept = std::isfinite(f.intercept) ? f.intercept : 0;
  if (f.monochrome1) {
    const unsigned bits = std::clamp(f.bits_stored, 1u, 32u);
    const double lo = f.is_signed ? -std::ldexp(1.0, static_cast<int>(bits) - 1) : 0.0;
    const double hi =
        f.is_signed ? std::ldexp(1.0, static_cast<int>(bits) - 1) - 1 : std::ldexp(1.0, static_cast<int>(bits)) - 1;
    r.invert_sum = r.apply(lo) + r.apply(hi);
    r.invert = true;
  }
  return r;
}

Volume assemble(const std::vector<FileImage>& files, const std::vector<Slice>& slices,
                std::vector<std::string>& warnings) {
  const FileImage& first = files.front();
  const std::size_t plane = static_cast<std::size_t>(first.columns * first.rows);
  std::vector<medical::Rescale> rescales;
  for (const FileImage& f : files) rescales.push_back(rescale_of(f, warnings));

  medical::ValueStats stats;
  visit_pixels(first.scalar, [&](auto tag) {
    using T = decltype(tag);
    for (const Slice& s : slices) {
      const T* src =
          reinterpret_cast<const T*>(files[s.file].pixels) + static_cast<std::size_t>(s.frame) * plane;
      medical::accumulate(stats, src, plane, rescales[s.file]);
    }
  });
  const ScalarType type = medical::fitting_type(stats, native_type(first.scalar));
  Volume volume({first.columns, first.rows, static_cast<std::int64_t>(slices.size())}, type);
  visit_pixels(first.scalar, [&](auto tag) {
    using T = decltype(tag);
    for (std::size_t k = 0; k < slices.size(); ++k) {
      const Slice& s = slices[k];
      const T* src =
          reinterpret_cast<const T*>(files[s.file].pixels) + static_cast<std::size_t>(s.frame) * plane;
      medical::store(volume, k * plane, src, plane, rescales[s.file]);
    }
  });
  return volume;
}

// The series the options ask for (or the largest). Throws argument if it is not there.
const Series& chosen_series(const std::vector<Series>& all, const DicomReadOptions& options, const std::string& where) {
  if (options.series_uid.empty()) return all.front();
  for (const Series& s : all)
    if (s.uid == options.series_uid) return s;
  std::string available;
  for (const Series& s : all) available += (available.empty() ? "" : ", ") + s.uid;
  throw Error(ErrorKind::argument, where + ": no series " + options.series_uid + " (found " + available + ")");
}

Volume read_series(const Series& series, const std::vector<FileImage>& files, const DicomReadOptions& options,
                   MedicalInfo* info, const std::string& where_input) {
  const std::string where = where_input + ": series " + (series.uid.empty() ? "(no SeriesInstanceUID)" : series.uid);
  check_consistent(files, where);

  const FileImage& first = files.front();
  const Vec3 row = normalize(first.row_dir), col = normalize(first.col_dir);
  const Vec3 normal = normalize(cross(row, col));
  if (length(normal) < 0.5 || std::abs(dot(row, col)) > 1e-3)
    throw Error(ErrorKind::format, first.path + ": ImageOrientationPatient rows and columns are not orthonormal");
  std::vector<std::string> warnings;
  const std::vector<Slice> slices = sorted_slices(files, normal);
  const double step = slice_step(slices, files, normal, options, where, warnings);

  Volume volume = assemble(files, slices, warnings);
  volume.set_spacing_mm({first.spacing_x, first.spacing_y, step});
  volume.set_origin_mm(slices.front().position);
  volume.set_direction(Mat3::from_columns(row, col, normal));
  volume.update_range();

  if (info) {
    const FileImage& lead = files[slices.front().file];
    *info = {};
    info->modality = series.files.front().modality;
    info->description = series.files.front().description;
    info->series_uid = series.uid;
    info->default_window = lead.window;
    if (info->default_window && lead.monochrome1) {
      std::vector<std::string> repeated;  // rescale_of's warnings were already collected
      info->default_window->center = rescale_of(lead, repeated).invert_sum - info->default_window->center;
    }
    if (files.size() == 1 && !first.has_position)
      warnings.push_back(first.path + ": no ImagePositionPatient; origin 0");
    info->warnings = std::move(warnings);
  }
  return volume;
}

// GDCM's work (the header scan and every file's decode) runs in a guarded child after the
// length screen; ordering and assembling the volume runs here, on the child's reply.
Volume read_from(const std::vector<fs::path>& files, const DicomReadOptions& options, MedicalInfo* info,
                 const std::string& where) {
  const std::vector<fs::path> screened = screen_files(files);
  const medical::ChildOutput out = medical::run_guarded(
      [&](medical::ChildSink& sink) {
        const std::vector<Series> all = scan_series(screened, where, files.size());
        const Series& series = chosen_series(all, options, where);
        std::vector<FileImage> decoded;
        for (const ScannedFile& scanned : series.files) decoded.push_back(decode_file(scanned.path, sink));
        sink.reply(encode_files(series, decoded));
      },
      where, "GDCM");
  Series series;
  const std::vector<FileImage> decoded = decode_files(out.reply(), series, out.pixels(), out.pixel_bytes());
  if (decoded.empty()) throw Error(ErrorKind::format, where + ": DICOM reader process: no files (internal error)");
  return read_series(series, decoded, options, info, where);
}

}  // namespace

Volume read_dicom(const fs::path& path, const DicomReadOptions& options, MedicalInfo* info) {
  quiet_gdcm();
  return read_from(collect_files(path), options, info, path.string());
}

Volume read_dicom(const std::vector<fs::path>& files, const DicomReadOptions& options, MedicalInfo* info) {
  quiet_gdcm();
  if (files.empty()) throw Error(ErrorKind::argument, "read_dicom: no files given");
  std::error_code ec;
  for (const fs::path& f : files)
    if (!fs::is_regular_file(f, ec)) throw Error(ErrorKind::io, f.string() + ": no such file");
  const std::string where =
      files.size() == 1 ? files.front().string()
                        : files.front().parent_path().string() + " (" + std::to_string(files.size()) + " files)";
  return read_from(files, options, info, where);
}

}  // namespace dasray
