#pragma once
// Internal to the DICOM reader: finding files, grouping them into series (dicom_scan.cpp),
// shared with the pixel and geometry stage (dicom_read.cpp).
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "dasray/io_medical.h"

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

// Scans headers (GDCM Scanner, stops before pixel data) and groups DICOM images by
// SeriesInstanceUID, most frames first, ties by UID. Non-DICOM or non-image files are dropped.
// `where` names the input in messages. Throws format when no DICOM image is found.
std::vector<Series> scan_series(const std::vector<std::filesystem::path>& files, const std::string& where);

}  // namespace dasray::dicom_detail
