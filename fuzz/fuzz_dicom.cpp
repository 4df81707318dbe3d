// libFuzzer harness: one DICOM file, read alone (read_dicom on the file: a slice or a multi-frame
// image) and listed (list_dicom_series), through GDCM and our code around it.
#include "dasray/error.h"
#include "dasray/io_medical.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const dasray::fuzz::TempFile file("input.dcm");
  file.write(data, size);
  try {
    (void)dasray::list_dicom_series(file.path());
  } catch (const dasray::Error&) {
  }
  try {
    dasray::DicomReadOptions options;
    options.allow_irregular_spacing = size % 2 == 1;
    dasray::MedicalInfo info;
    const dasray::Volume volume = dasray::read_dicom(file.path(), options, &info);
    (void)volume.value_max();
  } catch (const dasray::Error&) {
  }
  return 0;
}
