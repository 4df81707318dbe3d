#pragma once
// The scan being viewed, loaded once with everything a render reuses (the DAS gradient
// table, the histogram for the TF editor). Renders take a shared_ptr snapshot, so opening
// another scan never pulls a volume from under a render in flight.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "dasray/gradient_table.h"
#include "dasray/macrocell_grid.h"
#include "dasray/volume.h"

namespace dasray::serve {

struct LoadedScan {
  int id = 0;  // increases with every scan opened, so frames tell which one they show
  std::string name;
  Volume volume;
  GradientTable gradients;
  MacrocellGrid cells;  // empty-space skipping, built once like the gradients
  std::string default_preset;
  double histogram_lo = 0, histogram_hi = 0;
  std::vector<std::uint32_t> histogram;  // 256 bins over [lo, hi]
  double load_ms = 0, preprocess_ms = 0;
};

// Builds the gradient table and histogram for `volume`.
std::shared_ptr<const LoadedScan> prepare_scan(Volume volume, std::string name, int id, double load_ms);
// {"id", "name", "dims", "spacing", "value_min", "value_max", "default_preset", "histogram"}.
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
