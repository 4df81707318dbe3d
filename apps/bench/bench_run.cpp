#include "bench_run.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <optional>
#include <sstream>

#include <malloc.h>
#include <sys/resource.h>
#include <unistd.h>

#include "dasray/error.h"
#include "dasray/prepared_volume.h"
#include "dasray/image.h"
#include "dasray/metrics.h"
#include "metric_names.h"
#include "volume_source.h"

namespace dasray::cli {
namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// CPU seconds (user + system, all threads) this process has used: unlike wall time, other
// users of a shared machine barely move it.
double process_cpu_ms() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  const auto ms = [](const timeval& t) { return t.tv_sec * 1e3 + t.tv_usec * 1e-3; };
  return ms(usage.ru_utime) + ms(usage.ru_stime);
}

double proc_status_mib(const std::string& field) {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind(field + ":", 0) == 0) {
      std::istringstream fields(line.substr(field.size() + 1));
      double kib = NAN;
      fields >> kib;
      return kib / 1024.0;
    }
  return NAN;
}

// "1m05s", "42s"; "?" before anything has been timed.
std::string duration_text(double seconds) {
  if (!std::isfinite(seconds)) return "?";
  const long s = std::lround(seconds);
  char buffer[32];
  if (s >= 60)
    std::snprintf(buffer, sizeof buffer, "%ldm%02lds", s / 60, s % 60);
  else
    std::snprintf(buffer, sizeof buffer, "%lds", s);
  return buffer;
}

// "[ 3/40] cranium/anterior/das: ETA 2m10s" on stderr. The ETA assumes the items left cost
// what the finished ones did on average.
class Progress {
 public:
  explicit Progress(int total) : total_(total), start_(Clock::now()) {}
  void begin(const std::string& what) {
    const double elapsed_s = ms_since(start_) / 1000.0;
    const double eta = done_ > 0 ? elapsed_s / done_ * (total_ - done_) : NAN;
    const int width = static_cast<int>(std::to_string(total_).size());
    // A terminal gets one line rewritten in place; a log gets a line per render.
    std::fprintf(stderr, "%s[%*d/%d] %s: ETA %s%s", tty_ ? "\r\033[K" : "", width, done_ + 1, total_, what.c_str(),
                 duration_text(eta).c_str(), tty_ ? "" : "\n");
    std::fflush(stderr);
  }
  void end() {
    if (++done_ == total_ && tty_) std::fprintf(stderr, "\n");
  }
  double elapsed_s() const { return ms_since(start_) / 1000.0; }

 private:
  int total_, done_ = 0;
  Clock::time_point start_;
  bool tty_ = isatty(STDERR_FILENO) != 0;
};

// The median of `v` (sorted in place); NaN when empty.
double median(std::vector<double>& v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

struct TimeSummary {
  json median, min, max;
};

TimeSummary summarise(const std::vector<StageTimes>& runs) {
  TimeSummary s;
  const auto field = [&](double StageTimes::*member, const char* key) {
    std::vector<double> v;
    for (const StageTimes& t : runs) v.push_back(t.*member);
    s.median[key] = median(v);
    s.min[key] = v.front();
    s.max[key] = v.back();
  };
  field(&StageTimes::preprocess_ms, "preprocess");
  field(&StageTimes::sampling_ms, "sampling");
  field(&StageTimes::drawing_ms, "drawing");
  field(&StageTimes::total_ms, "total");
  return s;
}

// |reference - image| of the luma, times `gain`, clamped to 255: a gray PNG.
Image8 difference_image(const GrayImage& reference, const GrayImage& image, double gain) {
  Image8 out{reference.width, reference.height, 1, {}};
  out.pixels.resize(reference.values.size());
  for (std::size_t i = 0; i < reference.values.size(); ++i)
    out.pixels[i] = static_cast<std::uint8_t>(
        std::clamp(std::lround(std::abs(reference.values[i] - image.values[i]) * gain), 0L, 255L));
  return out;
}

json quality_json(const GrayImage& reference, const GrayImage& image) {
  json j;
  for (const std::string& name : all_metric_names()) put_metric(j, name, compare_metric(name, reference, image, nullptr));
  return j;
}

json no_reference_json(const GrayImage& image) {
  json j;
  for (const std::string& name : no_reference_metric_names()) put_metric(j, name, no_reference_metric(name, image));
  return j;
}

// A dataset's volume, prepared once (prepared_volume.h): the gradient table, macrocells and
// DAS block bounds are built and timed here, outside the timed renders; the parts only some
// configs need (the exact table, cubic coefficients) by their first, warm-up, render.
struct Prepared {
  const BenchDataset* dataset = nullptr;
  std::optional<PreparedVolume> volume;
  TransferFunction tf;
  double macrocell_ms = 0, das_bounds_ms = 0;
  double load_ms = 0, gradient_table_ms = 0;
};

RenderParams params_for(const BenchConfig& config, const BenchSpec& spec, const BenchDataset& d, const BenchView& v) {
  RenderParams p = config.params;
  p.width = spec.width;
  p.height = spec.height;
  p.camera = v.camera;
  p.threads = spec.threads;
  if (std::isnan(p.isovalue)) p.isovalue = d.isovalue;
  return p;
}

json settings_summary(const RenderParams& p) {
  return {{"mode", render_mode_name(p.mode)},
          {"step", p.step_voxels},
          {"filter", filter_name(p.filter)},
          {"distance", std::string(distance_function_name(p.distance.fn))},
          {"early_termination", p.early_termination},
          {"enhance", p.enhance},
          {"d1", p.das.d1},
          {"d2", p.das.d2},
          {"d_material", p.das.d_material},
          {"das_rule", das_rule_name(p.das.rule)},
          {"das_tolerance", p.das.tolerance},
          {"preintegrate", p.preintegrate}};
}

// One config on one dataset+view while its renders run. The configs of a view take turns,
// one render each per round, so a slow spell on a shared machine hits them all alike instead
// of whichever config happened to run through it.
struct ConfigRun {
  const BenchConfig* config = nullptr;
  RenderParams params;
  std::vector<StageTimes> times;
  std::vector<double> cpu_ms;
  double peak_mib = -INFINITY, render_mib = -INFINITY;  // the largest over the timed renders
  bool memory_known = true;
  RenderResult last;
};

// What a render of `run` is for. The peak memory is measured on its own render, never on a timed
// one: measuring it hands the freed heap back first (reset_peak_memory), so the render after
// faults every page of its image and depth in afresh, ~12 ms of a 512² frame on this VM (20 % of
// a fixed 0.5 frame), which a program rendering frame after frame never pays.
enum class RenderRole { warm_up, memory, timed };

void render_once(ConfigRun& run, const Prepared& data, RenderRole role) {
  run.last = RenderResult{};  // free the last image first, so the peak is this render's
  if (role == RenderRole::warm_up) {
    run.last = render(*data.volume, data.tf, run.params);
  } else if (role == RenderRole::memory) {
    run.memory_known = reset_peak_memory() && run.memory_known;
    const double resident_before = resident_memory_mib();
    run.last = render(*data.volume, data.tf, run.params);
    const double peak = peak_memory_mib();
    run.peak_mib = std::max(run.peak_mib, peak);
    run.render_mib = std::max(run.render_mib, peak - resident_before);
  } else {
    const double cpu_start = process_cpu_ms();
    run.last = render(*data.volume, data.tf, run.params);
    run.cpu_ms.push_back(process_cpu_ms() - cpu_start);
    run.times.push_back(run.last.stats.times);
  }
}

json record_of(ConfigRun& run, const BenchSpec& spec, const Prepared& data) {
  const RenderParams& p = run.params;
  const RenderStats& stats = run.last.stats;
  const TimeSummary t = summarise(run.times);
  json record = render_counters_json(stats);
  record.update(settings_summary(p));
  record["config"] = run.config->name;
  record["settings"] = run.config->settings;
  record["transfer_function"] = data.tf.name();
  record["times_ms"] = t.median;
  record["times_ms_min"] = t.min;
  record["times_ms_max"] = t.max;
  record["cpu_ms"] = median(run.cpu_ms);
  record["repeats"] = spec.repeats;
  record["warmup"] = spec.warmup;
  const bool das = p.mode == RenderMode::das || p.mode == RenderMode::das_iso;
  // Built once per dataset outside the timed renders (an enhanced copy builds its own, inside).
  record["gradient_table_ms"] = das && !p.enhance ? data.gradient_table_ms : 0.0;
  const auto rays = double(std::max<std::int64_t>(stats.rays, 1));
  record["terminated_early_fraction"] = double(stats.terminated_early) / rays;
  record["bisection_iterations_per_ray"] = double(stats.bisection_iterations) / rays;
  record["peak_memory_mib"] = run.memory_known ? json(run.peak_mib) : json(nullptr);
  record["render_memory_mib"] = run.memory_known ? json(run.render_mib) : json(nullptr);
  return record;
}

// The record of a config's last render, and its image and difference image; frees the image
// so that it does not count in the next config's peak memory.
json finish(ConfigRun& run, const BenchSpec& spec, const Prepared& data, const GrayImage& ref_gray,
            const std::filesystem::path& images, const std::string& relative, const BenchDataset& d,
            const BenchView& view) {
  const std::string& name = run.config->name;
  json record = record_of(run, spec, data);
  const Image8 rgb = to_rgb8(run.last.image);
  run.last = RenderResult{};
  const GrayImage gray = to_gray(rgb);
  write_png(images / (name + ".png"), rgb);
  write_png(images / (name + "_diff.png"), difference_image(ref_gray, gray, spec.difference_gain));
  record.update({{"dataset", d.name}, {"view", view.name}, {"reference", false}, {"output", relative + name + ".png"},
                 {"difference_image", relative + name + "_diff.png"}, {"difference_gain", spec.difference_gain}});
  record.update(quality_json(ref_gray, gray));
  return record;
}

bool dataset_present(const BenchDataset& d) {
  std::error_code ec;
  return !d.phantom.empty() || (!d.path.empty() && std::filesystem::exists(d.path, ec));
}

std::string dataset_source(const BenchDataset& d) {
  return d.phantom.empty() ? d.spelled_path : "phantom " + d.phantom + " " + std::to_string(d.phantom_size);
}

void prepare(Prepared& data, const BenchDataset& d) {
  VolumeSource source;
  source.input = d.path.string();
  source.phantom = d.phantom;
  source.phantom_size = d.phantom_size;
  const auto load_start = Clock::now();
  data.volume.emplace(source.load());
  data.load_ms = ms_since(load_start);
  data.tf = choose_transfer_function(d.tf, data.volume->volume());
  const auto table_start = Clock::now();
  data.volume->gradients();
  data.gradient_table_ms = ms_since(table_start);
  const auto cells_start = Clock::now();
  data.volume->macrocells();
  data.macrocell_ms = ms_since(cells_start);
  const auto bounds_start = Clock::now();
  data.volume->das_bounds();
  data.das_bounds_ms = ms_since(bounds_start);
}

json dataset_json(const BenchDataset& d, const Prepared* data) {
  json j = {{"name", d.name}, {"source", dataset_source(d)}, {"table", d.table}, {"note", d.note}};
  if (!data) {
    j["skipped"] = true;
    return j;
  }
  const Volume& v = data->volume->volume();
  j["skipped"] = false;
  j["dims"] = {v.dims().x, v.dims().y, v.dims().z};
  j["spacing_mm"] = {v.spacing_mm().x, v.spacing_mm().y, v.spacing_mm().z};
  j["value_range"] = {v.value_min(), v.value_max()};
  j["transfer_function"] = data->tf.name();
  j["load_ms"] = data->load_ms;
  j["gradient_table_ms"] = data->gradient_table_ms;
  j["gradient_table_mib"] = double(data->volume->gradients().bytes()) / (1024.0 * 1024.0);
  j["macrocell_grid_ms"] = data->macrocell_ms;
  j["das_bound_grid_ms"] = data->das_bounds_ms;
  return j;
}

}  // namespace

double peak_memory_mib() { return proc_status_mib("VmHWM"); }
double resident_memory_mib() { return proc_status_mib("VmRSS"); }

bool reset_peak_memory() {
  // Hand freed heap back first: glibc keeps it resident, which would hide a render's own peak.
  malloc_trim(0);
  std::ofstream out("/proc/self/clear_refs");
  out << "5";
  out.flush();
  return bool(out);
}

json run_bench(const BenchSpec& spec, const std::filesystem::path& out_dir) {
  // Fail on a missing dataset before rendering anything; optional ones are skipped loudly.
  std::vector<std::size_t> present;
  json datasets = json::array();  // in the spec's order, skipped ones included
  for (std::size_t i = 0; i < spec.datasets.size(); ++i) {
    const BenchDataset& d = spec.datasets[i];
    datasets.push_back(nullptr);
    if (dataset_present(d)) {
      present.push_back(i);
    } else if (d.optional) {
      std::fprintf(stderr, "dasray bench: skipping dataset '%s': %s not found\n", d.name.c_str(),
                   d.path.empty() ? "the shared data folder (../shared/data or $DASRAY_SHARED_DATA) was"
                                  : d.path.string().c_str());
      datasets[i] = dataset_json(d, nullptr);
    } else {
      throw Error(ErrorKind::io, "dataset '" + d.name + "': " +
                                     (d.path.empty() ? "no shared data folder (../shared/data or $DASRAY_SHARED_DATA)"
                                                     : d.path.string() + " not found"));
    }
  }
  const int per_view = 1 + static_cast<int>(spec.configs.size()) * (std::max(spec.warmup, 1) + spec.repeats);
  Progress progress(static_cast<int>(present.size() * spec.views.size()) * per_view);
  json runs = json::array();
  for (const std::size_t index : present) {
    const BenchDataset* d = &spec.datasets[index];
    Prepared data;
    data.dataset = d;
    prepare(data, *d);
    datasets[index] = dataset_json(*d, &data);
    for (const BenchView& view : spec.views) {
      const std::filesystem::path images = out_dir / "images" / d->name / view.name;
      std::filesystem::create_directories(images);
      const std::string prefix = d->name + "/" + view.name + "/";
      const std::string relative = "images/" + prefix;

      progress.begin(prefix + "reference");
      const RenderParams ref_params = params_for(spec.reference, spec, *d, view);
      const RenderResult ref = render(*data.volume, data.tf, ref_params);
      const Image8 ref_rgb = to_rgb8(ref.image);
      write_png(images / "reference.png", ref_rgb);
      const GrayImage ref_gray = to_gray(ref_rgb);
      json ref_record = render_counters_json(ref.stats);
      ref_record.update(settings_summary(ref_params));
      ref_record.update({{"dataset", d->name}, {"view", view.name}, {"config", "reference"}, {"reference", true},
                         {"settings", spec.reference.settings}, {"transfer_function", data.tf.name()},
                         {"times_ms", stage_times_json(ref.stats.times)}, {"output", relative + "reference.png"}});
      ref_record.update(no_reference_json(ref_gray));
      runs.push_back(ref_record);
      progress.end();

      std::vector<ConfigRun> config_runs(spec.configs.size());
      for (std::size_t i = 0; i < spec.configs.size(); ++i) {
        config_runs[i].config = &spec.configs[i];
        config_runs[i].params = params_for(spec.configs[i], spec, *d, view);
      }
      // The warm-up rounds, the last of which measures the peak memory (a spec without warm-up
      // gets that one round), then the timed ones.
      const int warm_up = std::max(spec.warmup, 1), rounds = warm_up + spec.repeats;
      for (int round = 0; round < rounds; ++round) {
        const bool timed = round >= warm_up;
        const RenderRole role = timed ? RenderRole::timed : round == warm_up - 1 ? RenderRole::memory : RenderRole::warm_up;
        const std::string label = timed ? " (repeat " + std::to_string(round - warm_up + 1) + "/" +
                                              std::to_string(spec.repeats) + ")"
                                        : " (warm-up)";
        for (ConfigRun& run : config_runs) {
          progress.begin(prefix + run.config->name + label);
          render_once(run, data, role);
          if (round == rounds - 1) runs.push_back(finish(run, spec, data, ref_gray, images, relative, *d, view));
          progress.end();
        }
      }
    }
  }
  std::fprintf(stderr, "dasray bench: %zu renders measured in %s\n", runs.size(),
               duration_text(progress.elapsed_s()).c_str());
  return {{"datasets", datasets}, {"runs", runs}};
}

}  // namespace dasray::cli
