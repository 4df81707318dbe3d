#include "scan_store.h"

#include <algorithm>
#include <chrono>

#include "dasray/first_picture.h"

namespace dasray::serve {

std::shared_ptr<const LoadedScan> prepare_scan(Volume volume, std::string name, int id, double load_ms) {
  const auto start = std::chrono::steady_clock::now();
  auto scan = std::make_shared<LoadedScan>();
  scan->id = id;
  scan->name = std::move(name);
  scan->load_ms = load_ms;
  scan->gradients = GradientTable(volume);
  scan->cells = MacrocellGrid(volume);
  // The same rule as `dasray render` (dasray/first_picture.h): CT presets need Hounsfield units.
  scan->default_preset = default_preset_name(volume);
  scan->histogram_lo = volume.value_min();
  scan->histogram_hi = volume.value_max() > volume.value_min() ? volume.value_max() : volume.value_min() + 1;
  scan->histogram.assign(256, 0);
  // Every voxel up to ~4M, then a stride: the editor needs the shape, not exact counts.
  const Dims d = volume.dims();
  const std::int64_t n = std::int64_t(d.x) * d.y * d.z;
  const std::int64_t stride = std::max<std::int64_t>(1, n / (1 << 22));
  const double scale = 256.0 / (scan->histogram_hi - scan->histogram_lo);
  for (std::int64_t i = 0; i < n; i += stride) {
    const std::int64_t x = i % d.x, y = (i / d.x) % d.y, z = i / (std::int64_t(d.x) * d.y);
    const int bin = static_cast<int>((volume.value_at(x, y, z) - scan->histogram_lo) * scale);
    ++scan->histogram[std::clamp(bin, 0, 255)];
  }
  scan->volume = std::move(volume);
  scan->preprocess_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return scan;
}

nlohmann::json scan_info(const LoadedScan& s) {
  const Dims d = s.volume.dims();
  const Vec3 sp = s.volume.spacing_mm(), o = s.volume.origin_mm();
  return {{"id", s.id},
          {"name", s.name},
          {"dims", {d.x, d.y, d.z}},
          {"spacing", {sp.x, sp.y, sp.z}},
          {"origin", {o.x, o.y, o.z}},
          {"value_min", s.volume.value_min()},
          {"value_max", s.volume.value_max()},
          {"default_preset", s.default_preset},
          {"load_ms", s.load_ms},
          {"preprocess_ms", s.preprocess_ms},
          {"histogram", {{"lo", s.histogram_lo}, {"hi", s.histogram_hi}, {"counts", s.histogram}}}};
}

}  // namespace dasray::serve
