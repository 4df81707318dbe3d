// DICOM: finding the files and grouping them into series by SeriesInstanceUID (GDCM Scanner).
#include <gdcmScanner.h>
#include <gdcmTrace.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <map>
#include <mutex>

#include "io_medical/dicom_internal.h"

namespace dasray {
namespace dicom_detail {

namespace fs = std::filesystem;

namespace {

const gdcm::Tag kSeriesUid(0x0020, 0x000e);
const gdcm::Tag kSeriesDescription(0x0008, 0x103e);
const gdcm::Tag kModality(0x0008, 0x0060);
const gdcm::Tag kRows(0x0028, 0x0010);
const gdcm::Tag kColumns(0x0028, 0x0011);
const gdcm::Tag kNumberOfFrames(0x0028, 0x0008);
const gdcm::Tag kSamplesPerPixel(0x0028, 0x0002);

// DICOM pads strings with spaces and UIDs with NUL; drop both ends.
std::string trimmed(const char* value) {
  if (!value) return {};
  std::string s(value);
  const auto is_pad = [](char c) { return c == ' ' || c == '\0' || c == '\t' || c == '\r' || c == '\n'; };
  while (!s.empty() && is_pad(s.back())) s.pop_back();
  std::size_t start = 0;
  while (start < s.size() && is_pad(s[start])) ++start;
  return s.substr(start);
}

std::int64_t to_count(const std::string& text, std::int64_t fallback) {
  if (text.empty()) return fallback;
  char* end = nullptr;
  const long long v = std::strtoll(text.c_str(), &end, 10);
  return end != text.c_str() && v > 0 ? v : fallback;
}

}  // namespace

void quiet_gdcm() {
  static std::once_flag once;
  std::call_once(once, [] {
    gdcm::Trace::SetDebug(false);
    gdcm::Trace::SetWarning(false);
    gdcm::Trace::SetError(false);
  });
}

std::vector<fs::path> collect_files(const fs::path& path) {
  std::error_code ec;
  if (fs::is_regular_file(path, ec)) return {path};
  if (!fs::is_directory(path, ec)) throw Error(ErrorKind::io, path.string() + ": no such file or folder");
  std::vector<fs::path> files;
  fs::recursive_directory_iterator it(path, fs::directory_options::skip_permission_denied, ec);
  if (ec) throw Error(ErrorKind::io, path.string() + ": cannot list the folder: " + ec.message());
  for (const fs::recursive_directory_iterator end; it != end; it.increment(ec)) {
    if (ec) throw Error(ErrorKind::io, path.string() + ": cannot list the folder: " + ec.message());
    if (it->is_regular_file(ec)) files.push_back(it->path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

std::vector<Series> scan_series(const std::vector<fs::path>& files, const std::string& where, std::size_t looked_at) {
  quiet_gdcm();
  gdcm::Scanner scanner;
  for (const gdcm::Tag& tag :
       {kSeriesUid, kSeriesDescription, kModality, kRows, kColumns, kNumberOfFrames, kSamplesPerPixel})
    scanner.AddTag(tag);
  std::vector<std::string> names;
  names.reserve(files.size());
  for (const fs::path& f : files) names.push_back(f.string());
  try {
    scanner.Scan(names);
  } catch (const std::exception& e) {
    throw Error(ErrorKind::format, where + ": scanning DICOM headers failed: " + e.what());
  }

  // Group image files (those with Rows and Columns) by series; std::map keeps UIDs sorted.
  std::map<std::string, Series> by_uid;
  for (const std::string& name : names) {
    if (!scanner.IsKey(name.c_str())) continue;
    ScannedFile file;
    file.path = name;
    file.rows = to_count(trimmed(scanner.GetValue(name.c_str(), kRows)), 0);
    file.columns = to_count(trimmed(scanner.GetValue(name.c_str(), kColumns)), 0);
    if (file.rows == 0 || file.columns == 0) continue;  // DICOMDIR, SR, RT plans: no pixels
    // GDCM asserts SamplesPerPixel <= 4 when it decodes pixels; refuse nonsense here.
    const std::int64_t samples = to_count(trimmed(scanner.GetValue(name.c_str(), kSamplesPerPixel)), 1);
    if (samples > 4)
      throw Error(ErrorKind::format, name + ": SamplesPerPixel (0028,0002) is " + std::to_string(samples) +
                                         ", expected 1 (grey) or 3 (colour)");
    file.frames = to_count(trimmed(scanner.GetValue(name.c_str(), kNumberOfFrames)), 1);
    file.series_uid = trimmed(scanner.GetValue(name.c_str(), kSeriesUid));
    file.description = trimmed(scanner.GetValue(name.c_str(), kSeriesDescription));
    file.modality = trimmed(scanner.GetValue(name.c_str(), kModality));
    Series& series = by_uid[file.series_uid];
    series.uid = file.series_uid;
    series.frame_count += file.frames;
    series.files.push_back(std::move(file));
  }
  if (by_uid.empty())
    throw Error(ErrorKind::format,
                where + ": no DICOM image found (" + std::to_string(looked_at) + " file(s) looked at)");

  std::vector<Series> series;
  for (auto& [uid, s] : by_uid) series.push_back(std::move(s));
  std::stable_sort(series.begin(), series.end(),
                   [](const Series& a, const Series& b) { return a.frame_count > b.frame_count; });
  return series;
}

std::vector<fs::path> screen_files(const std::vector<fs::path>& files) {
  std::vector<fs::path> kept;
  for (const fs::path& f : files) {
    const LengthCheck check = check_element_lengths(f.string());
    if (check.problem.empty()) {
      kept.push_back(f);
    } else if (check.has_preamble) {
      throw Error(ErrorKind::format, f.string() + ": " + check.problem);
    }
  }
  return kept;
}

std::vector<Series> scan_series_guarded(const std::vector<fs::path>& files, const std::string& where) {
  const std::vector<fs::path> screened = screen_files(files);
  const medical::ChildOutput out = medical::run_guarded(
      [&](medical::ChildSink& sink) { sink.reply(encode_series(scan_series(screened, where, files.size()))); }, where, "GDCM");
  return decode_series(out.reply());
}

}  // namespace dicom_detail

std::vector<DicomSeriesInfo> list_dicom_series(const std::filesystem::path& path) {
  using namespace dicom_detail;
  std::vector<DicomSeriesInfo> out;
  for (const Series& s : scan_series_guarded(collect_files(path), path.string())) {
    DicomSeriesInfo info;
    info.uid = s.uid;
    info.description = s.files.front().description;
    info.modality = s.files.front().modality;
    info.slice_count = s.frame_count;
    info.dims = {s.files.front().columns, s.files.front().rows, s.frame_count};
    out.push_back(std::move(info));
  }
  return out;
}

bool looks_like_dicom(const std::filesystem::path& path) {
  namespace fs = std::filesystem;
  const auto has_magic = [](const fs::path& file) {
    std::ifstream in(file, std::ios::binary);
    char buffer[132] = {};
    if (!in.read(buffer, sizeof buffer)) return false;
    return std::string(buffer + 128, 4) == "DICM";
  };
  std::error_code ec;
  if (fs::is_regular_file(path, ec)) return has_magic(path);
  if (!fs::is_directory(path, ec)) return false;
  for (const fs::directory_entry& entry : fs::directory_iterator(path, ec)) {
    if (entry.is_regular_file(ec) && has_magic(entry.path())) return true;
  }
  return false;
}

}  // namespace dasray
