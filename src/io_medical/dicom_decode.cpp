// DICOM: reading and decoding one file with GDCM's ImageReader. Runs in the guarded child
// process (guarded_child.h): a malformed file may make GDCM assert or allocate what its
// length fields claim, and only the child dies of it.
#include <gdcmImage.h>
#include <gdcmImageReader.h>
#include <gdcmReader.h>
#include <gdcmSequenceOfItems.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <new>
#include <sstream>

#include "io_medical/dicom_internal.h"

namespace dasray::dicom_detail {

namespace fs = std::filesystem;

namespace {

const gdcm::Tag kImagePosition(0x0020, 0x0032);
const gdcm::Tag kWindowCenter(0x0028, 0x1050);
const gdcm::Tag kWindowWidth(0x0028, 0x1051);
const gdcm::Tag kPerFrameGroups(0x5200, 0x9230);
const gdcm::Tag kPlanePosition(0x0020, 0x9113);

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

}  // namespace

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

FileImage decode_file(const std::string& path, medical::ChildSink& sink) {
  sink.working_on(path);
  gdcm::ImageReader reader;
  reader.SetFileName(path.c_str());
  bool ok = false;
  try {
    ok = reader.Read();
  } catch (const std::bad_alloc&) {
    throw;  // over the child's memory allowance: the parent says so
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

  // Dims are 32-bit each in GDCM: the product can overflow 64 bits.
  std::size_t expected = bytes_per_sample(f.scalar);
  for (std::int64_t n : {f.columns, f.rows, f.frames}) {
    if (__builtin_mul_overflow(expected, static_cast<std::size_t>(n), &expected))
      throw Error(ErrorKind::format, path + ": image size overflows");
  }
  if (expected > available_memory_bytes())
    throw Error(ErrorKind::memory, path + ": " + std::to_string(f.columns) + " x " + std::to_string(f.rows) + " x " +
                                       std::to_string(f.frames) + " pixels need " + std::to_string(expected >> 20) +
                                       " MiB, more than the memory available");
  if (image.GetBufferLength() != expected)
    throw Error(ErrorKind::format, path + ": pixel data decodes to " + std::to_string(image.GetBufferLength()) +
                                       " bytes, expected " + std::to_string(expected) + " for " +
                                       std::to_string(f.columns) + " x " + std::to_string(f.rows) + " x " +
                                       std::to_string(f.frames));
  check_not_truncated(path, reader.GetFile().GetHeader().GetDataSetTransferSyntax(), expected);
  char* out = nullptr;
  f.pixel_offset = sink.pixel_room(expected, &out);
  f.pixel_bytes = expected;
  bool decoded = false;
  try {
    decoded = image.GetBuffer(out);
  } catch (const std::bad_alloc&) {
    throw;
  } catch (const std::exception&) {
    decoded = false;
  }
  if (!decoded)
    throw Error(ErrorKind::unsupported,
                path + ": cannot decode the pixel data (transfer syntax " + std::string(syntax ? syntax : "?") + ")");
  return f;
}

}  // namespace dasray::dicom_detail
