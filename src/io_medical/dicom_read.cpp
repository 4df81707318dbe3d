// DICOM: decoding a series with GDCM's ImageReader, ordering slices by position, checking the
// spacing, and converting pixels (rescale, MONOCHROME1) into one Volume in patient LPS space.
#include <gdcmImage.h>
#include <gdcmImageReader.h>
#include <gdcmReader.h>
#include <gdcmSequenceOfItems.h>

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

const gdcm::Tag kImagePosition(0x0020, 0x0032);
const gdcm::Tag kWindowCenter(0x0028, 0x1050);
const gdcm::Tag kWindowWidth(0x0028, 0x1051);
const gdcm::Tag kPerFrameGroups(0x5200, 0x9230);
const gdcm::Tag kPlanePosition(0x0020, 0x9113);

// One decoded file: geometry as GDCM reports it (LPS, mm) plus its raw pixels.
struct FileImage {
  std::string path;
  std::int64_t columns = 0, rows = 0, frames = 1;
  gdcm::PixelFormat::ScalarType scalar = gdcm::PixelFormat::UNKNOWN;
  unsigned bits_stored = 0;
  bool is_signed = false;
  unsigned samples = 1;
  bool monochrome1 = false;
  Vec3 row_dir, col_dir, origin;
  bool has_position = false;
  std::vector<Vec3> frame_positions;  // Enhanced multi-frame: one per frame; else empty
  double spacing_x = 1, spacing_y = 1, spacing_z = 1;
  double slope = 1, intercept = 0;
  std::optional<WindowLevel> window;
  std::vector<char> pixels;
};

// A slice of the series: frame `frame` of file `file`, at `position` (LPS mm).
struct Slice {
  std::size_t file = 0;
  std::int64_t frame = 0;
  Vec3 position;
  double along = 0;  // position projected on the slice normal, mm
};

std::string element_string(const gdcm::DataSet& ds, const gdcm::Tag& tag) {
  if (!ds.FindDataElement(tag)) return {};
  const gdcm::ByteValue* bv = ds.GetDataElement(tag).GetByteValue();
  if (!bv || !bv->GetPointer()) return {};
  std::string s(bv->GetPointer(), bv->GetLength());
  while (!s.empty() && (s.back() == ' ' || s.back() == '\0')) s.pop_back();
  return s;
}

// Decimal-string values "a\b\c".
std::vector<double> ds_values(const std::string& text) {
  std::vector<double> values;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, '\\')) {
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (end == item.c_str() || !std::isfinite(v)) return {};
    values.push_back(v);
  }
  return values;
}

std::optional<WindowLevel> read_window(const gdcm::DataSet& ds) {
  const auto center = ds_values(element_string(ds, kWindowCenter));
  const auto width = ds_values(element_string(ds, kWindowWidth));
  if (center.empty() || width.empty() || width.front() <= 0) return std::nullopt;
  return WindowLevel{center.front(), width.front()};
}

// Enhanced multi-frame: ImagePositionPatient of every frame, from the per-frame functional groups.
std::vector<Vec3> read_frame_positions(const gdcm::DataSet& ds, std::int64_t frames) {
  std::vector<Vec3> positions;
  if (frames < 2 || !ds.FindDataElement(kPerFrameGroups)) return positions;
  const gdcm::SmartPointer<gdcm::SequenceOfItems> groups = ds.GetDataElement(kPerFrameGroups).GetValueAsSQ();
  if (!groups || static_cast<std::int64_t>(groups->GetNumberOfItems()) != frames) return positions;
  for (gdcm::SequenceOfItems::SizeType i = 1; i <= groups->GetNumberOfItems(); ++i) {
    const gdcm::DataSet& frame = groups->GetItem(i).GetNestedDataSet();
    if (!frame.FindDataElement(kPlanePosition)) return {};
    const gdcm::SmartPointer<gdcm::SequenceOfItems> plane = frame.GetDataElement(kPlanePosition).GetValueAsSQ();
    if (!plane || plane->GetNumberOfItems() < 1) return {};
    const auto v = ds_values(element_string(plane->GetItem(1).GetNestedDataSet(), kImagePosition));
    if (v.size() != 3) return {};
    positions.push_back({v[0], v[1], v[2]});
  }
  return positions;
}

std::string pi_name(gdcm::PhotometricInterpretation::PIType pi) {
  const char* name = gdcm::PhotometricInterpretation::GetPIString(pi);
  return name ? name : "?";
}

std::size_t bytes_per_sample(gdcm::PixelFormat::ScalarType t) {
  switch (t) {
    case gdcm::PixelFormat::UINT8:
    case gdcm::PixelFormat::INT8:
      return 1;
    case gdcm::PixelFormat::UINT16:
    case gdcm::PixelFormat::INT16:
      return 2;
    case gdcm::PixelFormat::UINT32:
    case gdcm::PixelFormat::INT32:
      return 4;
    default:
      return 0;
  }
}

// GDCM pads a native Pixel Data element cut short by the end of the file (with only a
// warning); find where its value starts and compare with the file size.
void check_not_truncated(const std::string& path, const gdcm::TransferSyntax& ts, std::size_t expected) {
  if (ts.IsEncapsulated() || ts == gdcm::TransferSyntax::DeflatedExplicitVRLittleEndian) return;
  gdcm::Reader header;
  header.SetFileName(path.c_str());
  const gdcm::Tag pixel_data(0x7fe0, 0x0010);
  if (!header.ReadUpToTag(pixel_data, {pixel_data})) return;
  std::error_code ec;
  const std::uintmax_t size = fs::file_size(path, ec);
  const std::size_t start = header.GetStreamCurrentPosition();
  if (!ec && start <= size && size - start < expected)
    throw Error(ErrorKind::format, path + ": Pixel Data is truncated: " + std::to_string(size - start) +
                                       " bytes left in the file, " + std::to_string(expected) + " expected");
}

FileImage load_file(const std::string& path) {
  gdcm::ImageReader reader;
  reader.SetFileName(path.c_str());
  bool ok = false;
  try {
    ok = reader.Read();
  } catch (const std::exception&) {
    ok = false;
  }
  if (!ok) throw Error(ErrorKind::format, path + ": GDCM cannot read it as a DICOM image (corrupt or truncated?)");
  const gdcm::Image& image = reader.GetImage();
  const gdcm::DataSet& ds = reader.GetFile().GetDataSet();
  const char* syntax = reader.GetFile().GetHeader().GetDataSetTransferSyntax().GetString();

  FileImage f;
  f.path = path;
  const unsigned* dims = image.GetDimensions();
  f.columns = dims[0];
  f.rows = dims[1];
  f.frames = image.GetNumberOfDimensions() > 2 ? std::max(1u, dims[2]) : 1;
  const gdcm::PixelFormat& pf = image.GetPixelFormat();
  f.scalar = pf.GetScalarType();
  f.bits_stored = pf.GetBitsStored();
  f.is_signed = pf.GetPixelRepresentation() == 1;
  f.samples = pf.GetSamplesPerPixel();
  const auto pi = image.GetPhotometricInterpretation().GetType();
  if (f.samples != 1 ||
      (pi != gdcm::PhotometricInterpretation::MONOCHROME1 && pi != gdcm::PhotometricInterpretation::MONOCHROME2))
    throw Error(ErrorKind::unsupported, path + ": PhotometricInterpretation " + pi_name(pi) + " with " +
                                            std::to_string(f.samples) +
                                            " sample(s) per pixel; only greyscale MONOCHROME1/2 is supported");
  f.monochrome1 = pi == gdcm::PhotometricInterpretation::MONOCHROME1;
  if (bytes_per_sample(f.scalar) == 0)
    throw Error(ErrorKind::unsupported, path + ": pixel format " + std::string(pf.GetScalarTypeAsString()) +
                                            "; expected 8, 16 or 32-bit integers");

  const double* dc = image.GetDirectionCosines();
  f.row_dir = {dc[0], dc[1], dc[2]};
  f.col_dir = {dc[3], dc[4], dc[5]};
  const double* origin = image.GetOrigin();
  f.origin = {origin[0], origin[1], origin[2]};
  f.frame_positions = read_frame_positions(ds, f.frames);
  f.has_position = ds.FindDataElement(kImagePosition) || !f.frame_positions.empty() ||
                   ds.FindDataElement(gdcm::Tag(0x5200, 0x9229));  // shared functional groups
  f.spacing_x = image.GetSpacing(0);
  f.spacing_y = image.GetSpacing(1);
  f.spacing_z = image.GetSpacing(2);
  f.slope = image.GetSlope();
  f.intercept = image.GetIntercept();
  f.window = read_window(ds);

  const std::size_t expected = static_cast<std::size_t>(f.columns * f.rows * f.frames) * bytes_per_sample(f.scalar);
  if (image.GetBufferLength() != expected)
    throw Error(ErrorKind::format, path + ": pixel data decodes to " + std::to_string(image.GetBufferLength()) +
                                       " bytes, expected " + std::to_string(expected) + " for " +
                                       std::to_string(f.columns) + " x " + std::to_string(f.rows) + " x " +
                                       std::to_string(f.frames));
  check_not_truncated(path, reader.GetFile().GetHeader().GetDataSetTransferSyntax(), expected);
  f.pixels.resize(expected);
  bool decoded = false;
  try {
    decoded = image.GetBuffer(f.pixels.data());
  } catch (const std::exception&) {
    decoded = false;
  }
  if (!decoded)
    throw Error(ErrorKind::unsupported,
                path + ": cannot decode the pixel data (transfer syntax " + std::string(syntax ? syntax : "?") + ")");
  return f;
}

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
          reinterpret_cast<const T*>(files[s.file].pixels.data()) + static_cast<std::size_t>(s.frame) * plane;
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
          reinterpret_cast<const T*>(files[s.file].pixels.data()) + static_cast<std::size_t>(s.frame) * plane;
      medical::store(volume, k * plane, src, plane, rescales[s.file]);
    }
  });
  return volume;
}

Volume read_series(const Series& series, const DicomReadOptions& options, MedicalInfo* info,
                   const std::string& where_input) {
  const std::string where = where_input + ": series " + (series.uid.empty() ? "(no SeriesInstanceUID)" : series.uid);
  std::vector<FileImage> files;
  for (const ScannedFile& scanned : series.files) files.push_back(load_file(scanned.path));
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

Volume read_from(const std::vector<fs::path>& files, const DicomReadOptions& options, MedicalInfo* info,
                 const std::string& where) {
  const std::vector<Series> all = scan_series(files, where);
  if (options.series_uid.empty()) return read_series(all.front(), options, info, where);
  for (const Series& s : all)
    if (s.uid == options.series_uid) return read_series(s, options, info, where);
  std::string available;
  for (const Series& s : all) available += (available.empty() ? "" : ", ") + s.uid;
  throw Error(ErrorKind::argument, where + ": no series " + options.series_uid + " (found " + available + ")");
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
