#include "scan_store.h"

#include <algorithm>
#include <chrono>

#include "dasray/error.h"
#include "dasray/first_picture.h"
#include "dasray/io.h"
#include "dasray/orientation.h"
#include "dasray/slice_stats.h"
#include "slice_protocol.h"

namespace dasray::serve {

std::shared_ptr<const LabelScene> ScanLabels::scene_for(const LabelColors& c) const {
  const std::string key = label_style_key(c);
  std::lock_guard lock(mutex_);
  if (!scene_ || key != scene_key_) {
    scene_ = std::make_shared<const LabelScene>(on_scan_grid, c);
    scene_key_ = key;
  }
  return scene_;
}

std::shared_ptr<const ScanLabels> load_scan_labels(const std::filesystem::path& file,
                                                   const std::filesystem::path& colors, const Volume& scan) {
  auto out = std::make_shared<ScanLabels>();
  out->name = file.filename().string();
  out->labels = read_volume(file);
  check_label_values(out->labels, file.string());
  out->on_scan_grid = labels_on_grid(out->labels, scan);
  out->colors = colors.empty() ? LabelColors{} : read_label_colors(colors);
  std::vector<bool> seen(65536, false);
  const Dims d = out->labels.dims();
  for (std::int64_t z = 0; z < d.z; ++z)
    for (std::int64_t y = 0; y < d.y; ++y)
      for (std::int64_t x = 0; x < d.x; ++x) seen[std::size_t(out->labels.value_at(x, y, z))] = true;
  for (int l = 1; l < 65536; ++l)
    if (seen[std::size_t(l)]) out->present.push_back(l);
  return out;
}

std::shared_ptr<const ScanLabels> carry_labels(const ScanLabels& from, const Volume& scan) {
  auto out = std::make_shared<ScanLabels>();
  out->name = from.name;
  out->labels = from.labels;
  out->on_scan_grid = labels_on_grid(from.labels, scan);
  out->colors = from.colors;
  out->present = from.present;
  return out;
}

std::shared_ptr<const LoadedScan> prepare_scan(Volume volume, std::string name, int id, double load_ms,
                                               const ScanExtras& extras) {
  const auto start = std::chrono::steady_clock::now();
  auto scan = std::make_shared<LoadedScan>();
  scan->id = id;
  scan->name = std::move(name);
  scan->load_ms = load_ms;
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
  scan->slice_window = default_slice_window(volume, extras.info);
  scan->hounsfield = volume.value_min() <= -900 && volume.value_max() >= 300;
  scan->labels = extras.labels;
  scan->volume = std::move(volume);
  scan->prepared.emplace(PreparedVolume::borrow(scan->volume));
  scan->prepared->gradients();
  scan->prepared->macrocells();
  scan->preprocess_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return scan;
}

namespace {

// Column-major: the world directions of the i, j and k axes.
nlohmann::json direction_columns(const Mat3& m) {
  nlohmann::json out = nlohmann::json::array();
  for (int a = 0; a < 3; ++a) out.push_back({m.column(a).x, m.column(a).y, m.column(a).z});
  return out;
}

nlohmann::json labels_info(const ScanLabels* labels) {
  if (!labels) return nullptr;
  nlohmann::json list = nlohmann::json::array();
  for (int l : labels->present) {
    const LabelStyle s = labels->colors.style(l);
    list.push_back({{"label", l}, {"name", s.name}, {"color", {s.r, s.g, s.b}}, {"opacity", s.opacity},
                    {"visible", s.visible}});
  }
  return {{"name", labels->name}, {"labels", list}};
}

// How many times each part of the prepared volume has been built (0 or 1): the bounded rule's
// bounds and the cubic coefficients are built by the first frame that needs them, then kept.
nlohmann::json parts_built(const LoadedScan& s) {
  if (!s.prepared) return nullptr;
  const PreparedVolume& p = *s.prepared;
  return {{"compact_gradients", p.times_built(PreparedPart::compact_gradients)},
          {"exact_gradients", p.times_built(PreparedPart::exact_gradients)},
          {"macrocells", p.times_built(PreparedPart::macrocells)},
          {"das_bounds", p.times_built(PreparedPart::das_bounds)},
          {"bspline_coefficients", p.times_built(PreparedPart::bspline_coefficients)},
          {"bspline_macrocells", p.times_built(PreparedPart::bspline_macrocells)}};
}

}  // namespace

nlohmann::json scan_info(const LoadedScan& s) {
  const Dims d = s.volume.dims();
  const Vec3 sp = s.volume.spacing_mm(), o = s.volume.origin_mm();
  return {{"id", s.id},
          {"name", s.name},
          {"dims", {d.x, d.y, d.z}},
          {"spacing", {sp.x, sp.y, sp.z}},
          {"origin", {o.x, o.y, o.z}},
          {"direction", direction_columns(s.volume.direction())},
          {"orientation", orientation_code(s.volume.direction())},
          {"value_min", s.volume.value_min()},
          {"value_max", s.volume.value_max()},
          {"default_preset", s.default_preset},
          {"load_ms", s.load_ms},
          {"preprocess_ms", s.preprocess_ms},
          {"histogram", {{"lo", s.histogram_lo}, {"hi", s.histogram_hi}, {"counts", s.histogram}}},
          {"slice_window", {{"window", s.slice_window.width}, {"level", s.slice_window.center}}},
          {"units", s.hounsfield ? "HU" : ""},
          {"labels", labels_info(s.labels.get())},
          {"parts_built", parts_built(s)}};
}

}  // namespace dasray::serve
