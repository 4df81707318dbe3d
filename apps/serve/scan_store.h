#pragma once
// The scan being viewed, loaded once with everything a render reuses (the prepared volume,
// the histogram for the TF editor). Renders take a shared_ptr snapshot, so opening
// another scan never pulls a volume from under a render in flight.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "dasray/io_medical.h"
#include "dasray/label_map.h"
#include "dasray/prepared_volume.h"
#include "dasray/volume.h"

namespace dasray::serve {

// The label map shown with the scan (`dasray serve SCAN --labels FILE`): as read (the slices
// sample it by world position, on its own grid) and carried onto the scan's grid for the 3D
// surfaces, whose scene is built for the styles the page asks for and kept until they change.
struct ScanLabels {
  std::string name;
  Volume labels;
  Volume on_scan_grid;
  LabelColors colors;
  std::vector<int> present;  // the label values that occur, sorted
  // The 3D surfaces for `colors`, built on first use (on the render worker) and cached by style.
  std::shared_ptr<const LabelScene> scene_for(const LabelColors& colors) const;

 private:
  mutable std::mutex mutex_;
  mutable std::string scene_key_;
  mutable std::shared_ptr<const LabelScene> scene_;
};

struct LoadedScan {
  LoadedScan() = default;
  LoadedScan(const LoadedScan&) = delete;  // `prepared` borrows `volume`
  LoadedScan& operator=(const LoadedScan&) = delete;

  int id = 0;  // increases with every scan opened, so frames tell which one they show
  std::string name;
  Volume volume;
  // `volume` prepared for rendering (prepared_volume.h): the gradient table and macrocells
  // built at load, the DAS block bounds and cubic coefficients by the first frame that needs
  // them, all kept for the scan's lifetime.
  std::optional<PreparedVolume> prepared;
  std::string default_preset;
  double histogram_lo = 0, histogram_hi = 0;
  std::vector<std::uint32_t> histogram;  // 256 bins over [lo, hi]
  double load_ms = 0, preprocess_ms = 0;
  WindowLevel slice_window;  // the slice panes' starting window (default_slice_window)
  std::shared_ptr<const ScanLabels> labels;  // null: no label map
  bool hounsfield = false;   // values in HU (CT): ROI statistics say so
};

// What a scan may come with besides its voxels.
struct ScanExtras {
  const MedicalInfo* info = nullptr;  // the reader's window, modality
  std::shared_ptr<const ScanLabels> labels;
};

// Reads a label map and its colour table (empty: the default palette) and carries it onto
// `scan`'s grid; throws Error naming the file for non-integer labels or a bad table.
std::shared_ptr<const ScanLabels> load_scan_labels(const std::filesystem::path& file,
                                                   const std::filesystem::path& colors, const Volume& scan);
// The same label map and colours carried onto another grid of the scan (a reoriented one).
std::shared_ptr<const ScanLabels> carry_labels(const ScanLabels& labels, const Volume& scan);

// Prepares `volume` (gradient table and macrocells) and builds its histogram.
std::shared_ptr<const LoadedScan> prepare_scan(Volume volume, std::string name, int id, double load_ms,
                                               const ScanExtras& extras = {});
// {"id", "name", "dims", "spacing", "origin", "direction", "value_min", "value_max",
//  "orientation", "default_preset", "histogram", "slice_window", "units", "labels", "parts_built"
//  (how many times each part of the prepared volume was built: 0 or 1)}.
nlohmann::json scan_info(const LoadedScan& scan);

class ScanStore {
 public:
  std::shared_ptr<const LoadedScan> current() const {
    std::lock_guard lock(mutex_);
    return current_;
  }
  void set(std::shared_ptr<const LoadedScan> scan) {
    std::lock_guard lock(mutex_);
    current_ = std::move(scan);
  }
  int next_id() {
    std::lock_guard lock(mutex_);
    return ++last_id_;
  }

 private:
  mutable std::mutex mutex_;
  std::shared_ptr<const LoadedScan> current_;
  int last_id_ = 0;
};

}  // namespace dasray::serve
