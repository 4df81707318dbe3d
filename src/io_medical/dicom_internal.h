#pragma once
// Internal to the DICOM reader: finding files and screening their lengths (dicom_lengths.cpp),
// grouping them into series (dicom_scan.cpp) and decoding one file (dicom_decode.cpp), which
// run with GDCM in a guarded child process and come back through dicom_wire.cpp; ordering the
// slices and assembling the volume (dicom_read.cpp) runs in the caller's process.
#include <gdcmPixelFormat.h>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "dasray/io_medical.h"
#include "dasray/vec.h"
#include "io_medical/guarded_child.h"

namespace dasray::dicom_detail {

// Silences GDCM's own stderr chatter once; our errors say what went wrong.
void quiet_gdcm();

// What the header scan learned about one file that holds a DICOM image.
struct ScannedFile {
  std::string path;
  std::string series_uid;
  std::string description;
  std::string modality;
  std::int64_t rows = 0, columns = 0, frames = 1;
};

struct Series {
  std::string uid;
  std::vector<ScannedFile> files;  // in path order
  std::int64_t frame_count = 0;
};

// Regular files under a folder (recursive, sorted by path) or the one file given. Throws io.
std::vector<std::filesystem::path> collect_files(const std::filesystem::path& path);

// The length sanity check (dicom_lengths.cpp): `problem` names the first element whose declared
// length runs past the end of the file (without the path), empty if none was found.
struct LengthCheck {
  bool has_preamble = false;  // "DICM" at byte 128
  std::string problem;
};
LengthCheck check_element_lengths(const std::string& path);

// The files GDCM may open: a file with the DICM preamble whose lengths fail the check refuses
// the whole input (it is a corrupt DICOM file); a file without it that fails is not DICOM for
// us and is left out, as GDCM's scan leaves out files it cannot parse.
std::vector<std::filesystem::path> screen_files(const std::vector<std::filesystem::path>& files);

// Scans headers (GDCM Scanner, stops before pixel data) and groups DICOM images by
// SeriesInstanceUID, most frames first, ties by UID. Non-DICOM or non-image files are dropped.
// `where` names the input in messages, `looked_at` is the number of files before screening.
// Throws format when no DICOM image is found. Call it in the guarded child.
std::vector<Series> scan_series(const std::vector<std::filesystem::path>& files, const std::string& where,
                                std::size_t looked_at);

// Runs scan_series in a guarded child (GDCM asserts and allocations stay there).
std::vector<Series> scan_series_guarded(const std::vector<std::filesystem::path>& files, const std::string& where);

// One decoded file: geometry as GDCM reports it (LPS, mm), and where its raw pixels lie in the
// guarded child's pixel buffer.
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
  std::size_t pixel_offset = 0, pixel_bytes = 0;
  const char* pixels = nullptr;  // set by the parent once the buffer is mapped
};

// Bytes per pixel sample of a GDCM scalar type (0: not an integer type we read).
std::size_t bytes_per_sample(gdcm::PixelFormat::ScalarType t);

// Reads and decodes one file with GDCM (in the guarded child); pixels go to the sink.
FileImage decode_file(const std::string& path, medical::ChildSink& sink);

// The child's reply: series found, and for read_dicom the chosen series' decoded files.
std::string encode_series(const std::vector<Series>& series);
std::vector<Series> decode_series(const std::string& bytes);
std::string encode_files(const Series& series, const std::vector<FileImage>& files);
// Sets each file's pixels pointer into `pixels` (checking its offset and size).
std::vector<FileImage> decode_files(const std::string& bytes, Series& series, const char* pixels,
                                    std::size_t pixel_bytes);

}  // namespace dasray::dicom_detail
