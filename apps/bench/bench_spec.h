#pragma once
// A `dasray bench` spec: datasets x views x renderer configurations, read from JSON.
// docs/BENCHMARKS.md documents the format; bench/specs/ holds the specs we run.
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "dasray/render.h"
#include "render_settings.h"

namespace dasray::cli {

struct BenchDataset {
  std::string name;
  std::filesystem::path path;  // resolved; empty for a phantom
  std::string spelled_path;    // as the spec wrote it ("shared:..."): what reports show, no machine path
  std::string phantom;         // shepp-logan, marschner-lobb, sphere; empty for a file
  int phantom_size = 128;
  bool optional = false;       // a missing file is skipped with a message instead of an error
  TransferChoice tf;
  double isovalue = std::numeric_limits<double>::quiet_NaN();  // DAS/iso T for every config; NaN: TF's
  std::string table;           // which paper table it stands in for ("Table 1"...), for report.md
  std::string note;            // free text shown in report.md
};

struct BenchView {
  std::string name;
  CameraParams camera;  // azimuth/elevation/zoom, a view preset already applied
};

struct BenchConfig {
  std::string name;
  RenderParams params;     // width, height, camera and threads are filled in per run
  nlohmann::json settings;  // the spec's keys, echoed into results.json
};

struct BenchSpec {
  std::filesystem::path file;  // where it was read from (empty: built in)
  int repeats = 5, warmup = 1;
  int width = 512, height = 512;
  int threads = 0;             // 0: all cores
  double difference_gain = 8;  // difference images show |reference - image| x gain (grey levels)
  std::vector<BenchDataset> datasets;
  std::vector<BenchView> views;
  BenchConfig reference;
  std::vector<BenchConfig> configs;
};

// Parses a spec; relative paths resolve against `base_dir` (the spec's folder). A path
// "shared:REST" resolves to REST under the shared data folder (shared_data_dir()). Throws
// dasray::Error(format) with a one-line message naming `source` and the offending field.
BenchSpec parse_bench_spec(const nlohmann::json& doc, const std::filesystem::path& base_dir,
                           const std::string& source);
// Reads and parses `path`; throws io when unreadable, format when malformed.
BenchSpec load_bench_spec(const std::filesystem::path& path);
// The built-in spec (bench/specs/default.json, compiled in): phantoms only.
BenchSpec default_bench_spec();

// The real-scan folder: $DASRAY_SHARED_DATA, else the first "shared/data" folder found beside
// `start` or one of its parents (so ../shared/data of a checkout); empty when none exists.
std::filesystem::path shared_data_dir(const std::filesystem::path& start);

// Applies one config key (step, mode, d1, distance, ...) to `params`; throws format naming
// `where` for an unknown key or a bad value. The one place that maps spec keys to RenderParams.
void apply_config_key(const std::string& key, const nlohmann::json& value, RenderParams& params,
                      const std::string& where);
// The keys apply_config_key accepts, for error messages and docs.
std::vector<std::string> config_key_names();

}  // namespace dasray::cli
