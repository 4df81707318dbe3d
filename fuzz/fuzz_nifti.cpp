// libFuzzer harness: uncompressed NIfTI-1/2 (.nii) through niftilib and our conversion.
#include "dasray/error.h"
#include "dasray/io_medical.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const dasray::fuzz::TempFile file("input.nii");
  file.write(data, size);
  try {
    dasray::MedicalInfo info;
    const dasray::Volume volume = dasray::read_nifti(file.path(), &info);
    (void)volume.value_max();
  } catch (const dasray::Error&) {
  }
  return 0;
}
