// DICOM: finding the files and grouping them into series by SeriesInstanceUID (GDCM Scanner).
#include <gdcmScanner.h>
#include <gdcmTrace.h>

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <fstream>
#include <map>
#include <mutex>

#include "io_medical/dicom_internal.h"

// AddressSanitizer reserves terabytes of address space, so the child's RLIMIT_AS must stay off.
#if defined(__SANITIZE_ADDRESS__)
#define DASRAY_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define DASRAY_ASAN 1
#endif
#endif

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

// Bytes of address space this process maps now (from /proc/self/statm), or 0 if unknown.
std::size_t mapped_bytes() {
  std::ifstream statm("/proc/self/statm");
  std::size_t pages = 0;
  return statm >> pages ? pages * static_cast<std::size_t>(::sysconf(_SC_PAGESIZE)) : 0;
}

// Scans the headers once in a child process first. Debian's GDCM is built with assert() on,
// and malformed files abort the process inside gdcm::Scanner (found by fuzz_dicom), or make it
// allocate gigabytes from a bogus length field; neither can be caught in-process. The child
// gets 256 MiB of address space beyond what is mapped now; if it dies or fails, the parent
// refuses the input with one line instead of dying with it. Headers are small, so the second
// scan costs little. Where fork fails, the scan runs unprotected.
void probe_scan_in_child(const std::vector<std::string>& names, const std::string& where) {
  const pid_t pid = ::fork();
  if (pid < 0) return;
  if (pid == 0) {
    // GDCM's assert text would be a second, confusing line: the parent reports instead.
    const int null_fd = ::open("/dev/null", O_WRONLY);
    if (null_fd >= 0) ::dup2(null_fd, STDERR_FILENO);
#if !defined(DASRAY_ASAN)
    const std::size_t mapped = mapped_bytes();
    if (mapped > 0) {
      const rlim_t limit = static_cast<rlim_t>(mapped + (std::size_t(256) << 20));
      const rlimit rl{limit, limit};
      ::setrlimit(RLIMIT_AS, &rl);
    }
#endif
    try {
      gdcm::Scanner scanner;
      scanner.AddTag(kRows);
      scanner.Scan(names);
    } catch (...) {
      ::_exit(3);
    }
    ::_exit(0);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return;
  }
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return;
  const std::string how = WIFSIGNALED(status) ? "aborted (signal " + std::to_string(WTERMSIG(status)) + ")"
                                              : "failed (exit " + std::to_string(WEXITSTATUS(status)) + ")";
  throw Error(ErrorKind::format, where + ": GDCM " + how + " reading the DICOM headers: a file is malformed");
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

std::vector<Series> scan_series(const std::vector<fs::path>& files, const std::string& where) {
  quiet_gdcm();
  gdcm::Scanner scanner;
  for (const gdcm::Tag& tag :
       {kSeriesUid, kSeriesDescription, kModality, kRows, kColumns, kNumberOfFrames, kSamplesPerPixel})
    scanner.AddTag(tag);
  std::vector<std::string> names;
  names.reserve(files.size());
  for (const fs::path& f : files) names.push_back(f.string());
  probe_scan_in_child(names, where);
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
                where + ": no DICOM image found (" + std::to_string(files.size()) + " file(s) looked at)");

  std::vector<Series> series;
  for (auto& [uid, s] : by_uid) series.push_back(std::move(s));
  std::stable_sort(series.begin(), series.end(),
                   [](const Series& a, const Series& b) { return a.frame_count > b.frame_count; });
  return series;
}

}  // namespace dicom_detail

std::vector<DicomSeriesInfo> list_dicom_series(const std::filesystem::path& path) {
  using namespace dicom_detail;
  std::vector<DicomSeriesInfo> out;
  for (const Series& s : scan_series(collect_files(path), path.string())) {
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
