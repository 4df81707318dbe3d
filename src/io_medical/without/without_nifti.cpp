// The NIfTI entry points of a library built with DASRAY_WITH_NIFTI=OFF (no niftilib): each
// throws unsupported naming the option.
#include <string>

#include "dasray/error.h"
#include "dasray/io_medical.h"

namespace dasray {
namespace {

[[noreturn]] void no_nifti(const std::filesystem::path& path) {
  throw Error(ErrorKind::unsupported,
              path.string() + ": this dasray was built without NIfTI (DASRAY_WITH_NIFTI=OFF, no niftilib)");
}

}  // namespace

Volume read_nifti(const std::filesystem::path& path, MedicalInfo*) { no_nifti(path); }

void write_nifti(const std::filesystem::path& path, const Volume&, int) { no_nifti(path); }

}  // namespace dasray
