// A program that only includes dasray's public headers and links dasray::dasray: it renders the
// Shepp-Logan phantom and exits 0 when the image shows it (some pixels opaque, the corners not).
#include <cstdio>

#include "dasray/error.h"
#include "dasray/io_medical.h"
#include "dasray/names.h"
#include "dasray/phantom.h"
#include "dasray/render.h"
#include "dasray/transfer_function.h"

int main() {
  const dasray::Volume volume = dasray::make_shepp_logan(48);
  dasray::RenderParams params;
  params.width = params.height = 64;
  params.mode = dasray::parse_render_mode("das");
  const dasray::RenderResult r = dasray::render(volume, dasray::make_preset("ct-soft", volume), params);
  int opaque = 0;
  for (int i = 3; i < int(r.image.pixels.size()); i += 4) opaque += r.image.pixels[i] > 0.5f;
  const float corner = r.image.pixels[3];
  std::printf("consumer: %s render, %d of %d pixels opaque, corner alpha %g\n",
              dasray::render_mode_name(params.mode).c_str(), opaque, params.width * params.height, corner);
#ifdef CONSUMER_WITHOUT_DICOM
  // Built with DASRAY_WITH_DICOM=OFF: the reader says so instead of failing to link.
  try {
    dasray::read_dicom(std::filesystem::path("scan.dcm"));
    return 1;
  } catch (const dasray::Error& e) {
    std::printf("consumer: %s\n", e.what());
    if (e.kind() != dasray::ErrorKind::unsupported) return 1;
  }
#endif
  return opaque > 100 && corner == 0.0f ? 0 : 1;
}
