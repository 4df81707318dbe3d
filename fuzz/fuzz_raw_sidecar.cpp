// libFuzzer harness: raw sidecar JSON (read_raw_sidecar), then read_raw of the same file with
// the layout it gave, so header_bytes / dims / type also reach the payload reader.
#include "dasray/error.h"
#include "dasray/io.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const dasray::fuzz::TempFile file("volume.raw.json");
  file.write(data, size);
  try {
    const dasray::RawLayout layout = dasray::read_raw_sidecar(file.path());
    const dasray::Volume volume = dasray::read_raw(file.path(), layout);
    (void)volume.value_max();
  } catch (const dasray::Error&) {
  }
  return 0;
}
