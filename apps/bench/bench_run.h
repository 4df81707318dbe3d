#pragma once
// Running a bench spec: every dataset x view x config, timed over repeats after a warm-up,
// compared with the dataset+view reference render. Writes the images as it goes and returns
// the records that become results.json.
#include <filesystem>
#include <nlohmann/json.hpp>

#include "bench_spec.h"

namespace dasray::cli {

// Renders everything in `spec`, writing images under out_dir/images/; progress goes to
// stderr. Returns {"datasets": [...], "runs": [...]} (keys as in docs/BENCHMARKS.md). Throws
// io when a non-optional dataset is missing (checked before anything is rendered).
nlohmann::json run_bench(const BenchSpec& spec, const std::filesystem::path& out_dir);

// The process's peak resident memory (VmHWM) and current resident memory (VmRSS) in MiB, read
// from /proc/self/status; NaN where unavailable.
double peak_memory_mib();
double resident_memory_mib();
// Resets VmHWM to the current RSS (writes "5" to /proc/self/clear_refs); false if refused.
bool reset_peak_memory();

}  // namespace dasray::cli
