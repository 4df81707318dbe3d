// dasray bench: the paper's Tables 1-4 and Figure 6 as measurements. Runs a spec (datasets x
// views x configs), writes results.json, report.md, the images and their difference images,
// and plots through bench/plot_results.py when Debian's python3-matplotlib is there.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <memory>
#include <thread>

#include <nlohmann/json.hpp>

#include "bench_assets.h"
#include "bench_report.h"
#include "bench_run.h"
#include "bench_spec.h"
#include "commands.h"
#include "dasray/atomic_file.h"
#include "dasray/error.h"
#include "dasray/frame_memory.h"

namespace dasray::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// Plots need matplotlib, which only Debian's interpreter has (python3 on PATH may be another).
constexpr const char* kPlotPython = "/usr/bin/python3";

struct BenchOptions {
  std::string spec;
  std::string out = "bench-out";
  int repeats = 0;  // 0: the spec's
  std::string size;
  bool no_plots = false;
  std::string from_results;  // rewrite report.md and the plots from this results.json, no renders
};

std::string shell_quoted(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("model name", 0) == 0 && line.find(':') != std::string::npos)
      return line.substr(line.find(':') + 2);
  return "unknown CPU";
}

// "0.52 0.61 0.70": other users of the machine, which wall times depend on.
std::string load_average() {
  std::ifstream in("/proc/loadavg");
  std::string one, five, fifteen;
  in >> one >> five >> fifteen;
  return in ? one + " " + five + " " + fifteen : "unknown";
}

std::string utc_now() {
  const std::time_t now = std::time(nullptr);
  char buffer[32];
  std::strftime(buffer, sizeof buffer, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  return buffer;
}

std::string reference_description(const RenderParams& p) {
  char buffer[160];
  std::snprintf(buffer, sizeof buffer, "%s step %g voxel, %s, %s", render_mode_name(p.mode).c_str(), p.step_voxels,
                filter_name(p.filter).c_str(), p.early_termination ? "early termination" : "no early termination");
  return buffer;
}

std::string command_line(const BenchOptions& o) {
  std::string c = "dasray bench";
  if (!o.spec.empty()) c += " --spec " + o.spec;
  c += " --out " + o.out;
  if (o.repeats) c += " --repeats " + std::to_string(o.repeats);
  if (!o.size.empty()) c += " --size " + o.size;
  if (o.no_plots) c += " --no-plots";
  return c;
}

void write_text(const fs::path& path, const std::string& text) {
  write_file_atomically(path, [&](std::ostream& out) { out << text; });
}

// Runs the plot script written beside results.json; returns false (and says why) when it cannot.
bool make_plots(const fs::path& out_dir) {
  const fs::path script = out_dir / "plot_results.py";
  write_text(script, kPlotResultsScript);
  const std::string probe = std::string(kPlotPython) + " -c 'import matplotlib' >/dev/null 2>&1";
  const std::string rerun = std::string(kPlotPython) + " " + shell_quoted(script.string()) + " " +
                            shell_quoted((out_dir / "results.json").string());
  if (std::system(probe.c_str()) != 0) {
    std::fprintf(stderr,
                 "dasray bench: plots skipped: %s cannot import matplotlib (apt-get install python3-matplotlib), "
                 "then run: %s\n",
                 kPlotPython, rerun.c_str());
    return false;
  }
  if (std::system(rerun.c_str()) != 0) {
    std::fprintf(stderr, "dasray bench: the plot script failed; rerun: %s\n", rerun.c_str());
    return false;
  }
  return true;
}

// Writes report.md (and the plots unless --no-plots) into out_dir from `results`.
void write_report(const json& results, const fs::path& out_dir, bool plots) {
  const bool plotted = plots && make_plots(out_dir);
  std::string report = bench_report_markdown(results);
  if (plotted) {
    const std::string section =
        "## Plots\n\n![time per stage](plots/times.png)\n\n![quality against time](plots/pareto.png)\n\n";
    const std::size_t at = report.find("## DAS against");
    report.insert(at == std::string::npos ? report.size() : at, section);
  }
  write_text(out_dir / "report.md", report);
  std::printf("dasray bench: %s/results.json, %s/report.md%s\n", out_dir.string().c_str(), out_dir.string().c_str(),
              plotted ? (", " + out_dir.string() + "/plots/").c_str() : "");
}

json read_results(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw Error(ErrorKind::io, path.string() + ": cannot open");
  try {
    json results = json::parse(in);
    if (!results.is_object() || !results.contains("runs") || !results.contains("datasets"))
      throw Error(ErrorKind::format, path.string() + ": not a dasray bench results.json (no runs/datasets)");
    return results;
  } catch (const json::exception& e) {
    throw Error(ErrorKind::format, path.string() + ": not valid JSON (" + e.what() + ")");
  }
}

int run_bench_command(const BenchOptions& o) {
  const fs::path out_dir = o.out;
  if (!o.from_results.empty()) {
    json results = read_results(o.from_results);
    results["equal_psnr"] = equal_psnr_comparison(results["runs"]);
    std::error_code ec;
    fs::create_directories(out_dir, ec);
    if (fs::absolute(o.from_results, ec) != fs::absolute(out_dir / "results.json", ec))
      write_text(out_dir / "results.json", results.dump(1) + "\n");
    write_report(results, out_dir, !o.no_plots);
    return 0;
  }
  BenchSpec spec = o.spec.empty() ? default_bench_spec() : load_bench_spec(o.spec);
  if (o.repeats > 0) spec.repeats = o.repeats;
  if (!o.size.empty()) {
    int w = 0, h = 0;
    char tail = 0;
    if (std::sscanf(o.size.c_str(), "%dx%d%c", &w, &h, &tail) != 2 || w <= 0 || h <= 0)
      throw Error(ErrorKind::argument, "--size '" + o.size + "': expected WIDTHxHEIGHT, e.g. 512x512");
    spec.width = w;
    spec.height = h;
  }
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec || !fs::is_directory(out_dir))
    throw Error(ErrorKind::io, out_dir.string() + ": cannot create the output folder");

  // Frame after frame, as the viewer renders them: each frame's buffers reuse the last one's
  // pages instead of faulting fresh ones in (~15 ms of a 512² frame on this VM; VTK's caster
  // keeps its image between frames too).
  keep_frame_memory_resident();
  const std::string load_before = load_average();
  json results = run_bench(spec, out_dir);
  results["spec"] = o.spec.empty() ? "built-in bench/specs/default.json" : o.spec;
  results["command"] = command_line(o);
  results["date"] = utc_now();
  results["machine"] = {{"cpu", cpu_model()}, {"hardware_threads", std::thread::hardware_concurrency()},
                        {"render_threads", spec.threads},
                        {"load_average_before", load_before}, {"load_average_after", load_average()}};
  results["width"] = spec.width;
  results["height"] = spec.height;
  results["repeats"] = spec.repeats;
  results["warmup"] = spec.warmup;
  results["difference_gain"] = spec.difference_gain;
  results["reference_description"] = reference_description(spec.reference.params);
  results["equal_psnr"] = equal_psnr_comparison(results["runs"]);
  write_text(out_dir / "results.json", results.dump(1) + "\n");
  write_report(results, out_dir, !o.no_plots);
  return 0;
}

}  // namespace

void add_bench_command(CLI::App& app, Action& action) {
  auto o = std::make_shared<BenchOptions>();
  CLI::App* cmd = app.add_subcommand(
      "bench", "Benchmark renderer configs on datasets and views: stage times, memory, quality against a reference");
  cmd->add_option("--spec", o->spec, "Bench spec (JSON; docs/BENCHMARKS.md); default: the built-in phantom spec");
  cmd->add_option("--out", o->out, "Output folder (results.json, report.md, images/, plots/)")->capture_default_str();
  cmd->add_option("--repeats", o->repeats, "Timed renders per config, overriding the spec")->check(CLI::Range(1, 1000));
  cmd->add_option("--size", o->size, "Image size WIDTHxHEIGHT, overriding the spec");
  cmd->add_flag("--no-plots", o->no_plots, "Do not run the plot script");
  cmd->add_option("--from-results", o->from_results,
                  "Rewrite report.md and the plots in --out from this results.json without rendering");
  cmd->callback([o, &action] { action = [o] { return run_bench_command(*o); }; });
}

}  // namespace dasray::cli
