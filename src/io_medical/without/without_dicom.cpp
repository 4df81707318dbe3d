// The DICOM entry points of a library built with DASRAY_WITH_DICOM=OFF (no GDCM): each throws
// unsupported naming the option; looks_like_dicom still recognises the file, so the message is
// this one and not "unknown format".
#include <fstream>
#include <string>

#include "dasray/error.h"
#include "dasray/io_medical.h"

namespace dasray {
namespace {

[[noreturn]] void no_dicom(const std::string& what) {
  throw Error(ErrorKind::unsupported, what + ": this dasray was built without DICOM (DASRAY_WITH_DICOM=OFF, no GDCM)");
}

}  // namespace

std::vector<DicomSeriesInfo> list_dicom_series(const std::filesystem::path& path) { no_dicom(path.string()); }

Volume read_dicom(const std::filesystem::path& path, const DicomReadOptions&, MedicalInfo*) { no_dicom(path.string()); }

Volume read_dicom(const std::vector<std::filesystem::path>& files, const DicomReadOptions&, MedicalInfo*) {
  no_dicom(files.empty() ? std::string("DICOM files") : files.front().string());
}

bool looks_like_dicom(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  char buffer[132] = {};
  return in.read(buffer, sizeof buffer) && std::string(buffer + 128, 4) == "DICM";
}

}  // namespace dasray
