#include "bench_report.h"

#include "metric_names.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <vector>

namespace dasray::cli {
namespace {

using nlohmann::json;

double num(const json& j, const char* key) {
  return j.contains(key) && j[key].is_number() ? j[key].get<double>() : NAN;
}

double total_ms(const json& run) { return num(run["times_ms"], "total"); }

bool is_fixed_baseline(const json& run) {
  if (run.value("reference", false) || run.value("mode", "") != "fixed") return false;
  for (const auto& [key, value] : run["settings"].items())
    if (key != "mode" && key != "step") return false;
  return true;
}

bool is_plain_das(const json& run) {
  return !run.value("reference", false) && run.value("mode", "") == "das" && run.value("distance", "") == "none" &&
         !run.value("enhance", false) && run.value("filter", "") == "trilinear";
}

double lerp(double a, double b, double f) { return a + (b - a) * f; }

// The baselines of one dataset+view, by rising PSNR.
std::vector<json> baselines(const json& runs, const std::string& dataset, const std::string& view) {
  std::vector<json> out;
  for (const json& r : runs)
    if (r["dataset"] == dataset && r["view"] == view && is_fixed_baseline(r) && std::isfinite(num(r, "psnr")))
      out.push_back(r);
  std::sort(out.begin(), out.end(), [](const json& a, const json& b) { return num(a, "psnr") < num(b, "psnr"); });
  return out;
}

json compare_one(const json& das, const std::vector<json>& base) {
  const double p = num(das, "psnr");
  json c = {{"dataset", das["dataset"]}, {"view", das["view"]}, {"config", das["config"]}, {"psnr", p},
            {"das_ms", total_ms(das)}, {"das_with_table_ms", total_ms(das) + num(das, "gradient_table_ms")},
            {"das_samples_per_ray", num(das, "samples_per_ray")}};
  if (base.empty() || !std::isfinite(p)) return c;
  const json* lo = &base.front();
  const json* hi = &base.front();
  double f = 0;
  std::string bound = "none";
  if (p > num(base.back(), "psnr")) {
    lo = hi = &base.back();  // even the finest baseline is worse: fixed needs more than it
    bound = "lower";
  } else if (p < num(base.front(), "psnr")) {
    bound = "upper";  // even the coarsest baseline is better: fixed needs less than it
  } else {
    for (std::size_t i = 0; i + 1 < base.size(); ++i)
      if (p >= num(base[i], "psnr") && p <= num(base[i + 1], "psnr")) {
        lo = &base[i];
        hi = &base[i + 1];
        const double span = num(*hi, "psnr") - num(*lo, "psnr");
        f = span > 0 ? (p - num(*lo, "psnr")) / span : 0;
        break;
      }
  }
  const auto log_lerp = [&](double a, double b) { return std::exp(lerp(std::log(a), std::log(b), f)); };
  const double fixed_ms = log_lerp(total_ms(*lo), total_ms(*hi));
  const double fixed_cpu_ms = log_lerp(num(*lo, "cpu_ms"), num(*hi, "cpu_ms"));
  c["das_cpu_ms"] = num(das, "cpu_ms");
  c["fixed_cpu_ms"] = fixed_cpu_ms;
  c["speedup_cpu"] = fixed_cpu_ms / num(das, "cpu_ms");
  c["fixed_ms"] = fixed_ms;
  c["fixed_step"] = log_lerp(num(*lo, "step"), num(*hi, "step"));
  c["fixed_samples_per_ray"] = log_lerp(num(*lo, "samples_per_ray"), num(*hi, "samples_per_ray"));
  c["bracket"] = {(*lo)["config"], (*hi)["config"]};
  c["bound"] = bound;
  c["speedup"] = fixed_ms / total_ms(das);
  c["speedup_with_table"] = fixed_ms / num(c, "das_with_table_ms");
  return c;
}

// --- Markdown ---

std::string fmt(double v, const char* format = "%.1f") {
  if (!std::isfinite(v)) return std::isinf(v) ? (v > 0 ? "inf" : "-inf") : "–";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, format, v);
  return buffer;
}

double metric(const json& run, const char* key) { return get_metric(run, key); }

struct Column {
  std::string title;
  std::function<std::string(const json&)> cell;
};

std::string table(const std::vector<json>& rows, const std::vector<Column>& columns) {
  std::string md = "|";
  for (const Column& c : columns) md += " " + c.title + " |";
  md += "\n|";
  for (std::size_t i = 0; i < columns.size(); ++i) md += i ? "---:|" : "---|";
  md += "\n";
  for (const json& r : rows) {
    md += "|";
    for (const Column& c : columns) md += " " + c.cell(r) + " |";
    md += "\n";
  }
  return md + "\n";
}

Column config_column() {
  return {"config", [](const json& r) { return "`" + r["config"].get<std::string>() + "`"; }};
}
Column ms_column(const std::string& title, const char* stage) {
  return {title, [stage](const json& r) { return fmt(num(r["times_ms"], stage)); }};
}
Column metric_column(const std::string& title, const char* key, const char* format) {
  return {title, [key, format](const json& r) { return fmt(metric(r, key), format); }};
}

std::string speedup_text(const json& c) {
  if (!c.contains("speedup")) return "–";
  const std::string bound = c["bound"];
  return (bound == "lower" ? "> " : bound == "upper" ? "< " : "") + fmt(num(c, "speedup"), "%.2f") + "×";
}

std::string equal_psnr_table(const json& comparisons) {
  std::vector<json> rows(comparisons.begin(), comparisons.end());
  return table(rows,
               {{"dataset / view", [](const json& c) { return c["dataset"].get<std::string>() + " / " + c["view"].get<std::string>(); }},
                config_column(),
                {"PSNR", [](const json& c) { return fmt(num(c, "psnr")) + " dB"; }},
                {"DAS samples/ray", [](const json& c) { return fmt(num(c, "das_samples_per_ray")); }},
                {"DAS ms", [](const json& c) { return fmt(num(c, "das_ms")); }},
                {"fixed step at equal PSNR", [](const json& c) { return fmt(num(c, "fixed_step"), "%.2f"); }},
                {"fixed samples/ray", [](const json& c) { return fmt(num(c, "fixed_samples_per_ray")); }},
                {"fixed ms", [](const json& c) { return fmt(num(c, "fixed_ms")); }},
                {"speed-up", speedup_text},
                {"speed-up in CPU time",
                 [](const json& c) { return c.contains("speedup_cpu") ? fmt(num(c, "speedup_cpu"), "%.2f") + "×" : "–"; }},
                {"speed-up incl. gradient table",
                 [](const json& c) { return c.contains("speedup") ? fmt(num(c, "speedup_with_table"), "%.2f") + "×" : "–"; }}});
}

double median_of(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

// Speed-ups within this of 1 count as level: repeat-to-repeat noise on a shared machine.
constexpr double kLevel = 0.05;

// One plain sentence per time measure on DAS with default parameters (settings: only "mode").
std::string verdict(const json& comparisons, const json& runs) {
  std::vector<std::string> das_defaults;
  for (const json& r : runs)
    if (is_plain_das(r) && r["settings"].size() == 1) das_defaults.push_back(r["config"]);
  std::string md;
  for (const auto& [key, label] : {std::pair<const char*, const char*>{"speedup", "wall time"},
                                   std::pair<const char*, const char*>{"speedup_cpu", "CPU time"}}) {
    std::vector<double> speedups;
    int faster = 0, level = 0;
    for (const json& c : comparisons)
      if (c.contains(key) && std::find(das_defaults.begin(), das_defaults.end(), c["config"]) != das_defaults.end()) {
        const double x = num(c, key);
        speedups.push_back(x);
        faster += x > 1 + kLevel;
        level += std::abs(x - 1) <= kLevel;
      }
    if (speedups.empty()) continue;
    const int n = int(speedups.size()), slower = n - faster - level;
    const auto [lo, hi] = std::minmax_element(speedups.begin(), speedups.end());
    const std::string answer = faster == n ? "**Yes**" : slower == n ? "**No**" : faster == 0 ? "**No, at best level**"
                                                                                              : "**Mixed**";
    md += "- " + answer + " by " + label + ": at equal PSNR, DAS with default parameters is faster than fixed-step " +
          "sampling (by more than " + fmt(100 * kLevel, "%.0f") + " %) in " + std::to_string(faster) + ", level in " +
          std::to_string(level) + " and slower in " + std::to_string(slower) + " of " + std::to_string(n) +
          " dataset/views; speed-up " + fmt(*lo, "%.2f") + "×–" + fmt(*hi, "%.2f") + "×, median " +
          fmt(median_of(speedups), "%.2f") + "× (gradient table not counted).\n";
  }
  // Samples per ray at equal PSNR: the algorithm's claim, independent of what a sample costs.
  std::vector<double> ratios;
  for (const json& c : comparisons)
    if (c.contains("fixed_samples_per_ray") && c.value("bound", "") == "none" &&
        std::find(das_defaults.begin(), das_defaults.end(), c["config"]) != das_defaults.end())
      ratios.push_back(num(c, "fixed_samples_per_ray") / num(c, "das_samples_per_ray"));
  if (!ratios.empty()) {
    const auto [lo, hi] = std::minmax_element(ratios.begin(), ratios.end());
    md += "- By samples per ray: at DAS's PSNR, fixed-step sampling takes " + fmt(*lo, "%.2f") + "×–" +
          fmt(*hi, "%.2f") + "× as many samples per ray as DAS with default parameters (median " +
          fmt(median_of(ratios), "%.2f") + "×). Time speed-ups are smaller because a DAS sample costs more.\n";
  }
  return md.empty() ? "" : md + "\n";
}

std::string view_section(const json& runs, const std::string& dataset, const std::string& view) {
  std::vector<json> all, tested, distance;
  for (const json& r : runs)
    if (r["dataset"] == dataset && r["view"] == view) {
      all.push_back(r);
      if (!r.value("reference", false)) tested.push_back(r);
      if (!r.value("reference", false) && r.value("mode", "") == "das" && !r.value("enhance", false) &&
          r.value("filter", "") == "trilinear" &&
          (r.value("distance", "") != "none" || r["settings"].size() <= 1))
        distance.push_back(r);
    }
  std::string md = "### " + dataset + " / " + view + "\n\n";
  md += "Time per stage (Tables 1 and 4), ms, median of the repeats; preprocessing includes the gradient table "
        "for DAS:\n\n";
  md += table(tested, {config_column(),
                       {"preprocessing",
                        [](const json& r) { return fmt(num(r["times_ms"], "preprocess") + num(r, "gradient_table_ms")); }},
                       ms_column("sampling", "sampling"), ms_column("drawing", "drawing"), ms_column("total", "total"),
                       {"total min–max",
                        [](const json& r) {
                          return fmt(num(r["times_ms_min"], "total")) + "–" + fmt(num(r["times_ms_max"], "total"));
                        }},
                       {"CPU ms", [](const json& r) { return fmt(num(r, "cpu_ms")); }},
                       {"samples/ray", [](const json& r) { return fmt(num(r, "samples_per_ray")); }},
                       {"early-terminated", [](const json& r) { return fmt(100 * num(r, "terminated_early_fraction"), "%.0f %%"); }},
                       {"peak MiB", [](const json& r) { return fmt(num(r, "peak_memory_mib"), "%.0f"); }}});
  md += "Drawing time and SNR (Table 2):\n\n";
  md += table(tested, {config_column(),
                       {"samples/ray", [](const json& r) { return fmt(num(r, "samples_per_ray")); }},
                       {"bisection iterations/ray", [](const json& r) { return fmt(num(r, "bisection_iterations_per_ray"), "%.2f"); }},
                       {"sampling + drawing ms",
                        [](const json& r) { return fmt(num(r["times_ms"], "sampling") + num(r["times_ms"], "drawing")); }},
                       metric_column("SNR dB", "snr", "%.1f"), metric_column("PSNR dB", "psnr", "%.1f")});
  if (distance.size() > 1) {
    md += "Distance functions (Table 3), against the reference without a distance function:\n\n";
    md += table(distance, {config_column(), metric_column("LCC", "lcc", "%.3f"), metric_column("SROCC", "srocc", "%.3f"),
                           metric_column("SSIM", "ssim", "%.3f"), metric_column("MS-SSIM", "ms_ssim", "%.3f"),
                           metric_column("PSNR dB", "psnr", "%.1f")});
  }
  md += "Image quality (Figure 6); the reference row has no full-reference metrics:\n\n";
  md += table(all, {config_column(), metric_column("entropy bits", "entropy", "%.3f"),
                    metric_column("contrast", "contrast", "%.0f"), metric_column("sharpness", "sharpness", "%.3f"),
                    metric_column("SNR dB", "snr", "%.1f"), metric_column("PSNR dB", "psnr", "%.1f"),
                    metric_column("SSIM", "ssim", "%.4f")});
  return md;
}

}  // namespace

json equal_psnr_comparison(const json& runs) {
  json out = json::array();
  for (const json& r : runs)
    if (is_plain_das(r)) out.push_back(compare_one(r, baselines(runs, r["dataset"], r["view"])));
  return out;
}

std::string bench_report_markdown(const json& results) {
  const json& runs = results["runs"];
  std::string md = "# dasray bench report\n\n";
  md += "- spec: `" + results.value("spec", std::string("built-in")) + "`\n";
  md += "- command: `" + results.value("command", std::string()) + "`\n";
  md += "- machine: " + results["machine"].value("cpu", std::string("?")) + ", " +
        std::to_string(results["machine"].value("hardware_threads", 0)) + " hardware threads; load average (1, 5, 15 min) " +
        results["machine"].value("load_average_before", std::string("?")) + " before, " +
        results["machine"].value("load_average_after", std::string("?")) + " after\n";
  md += "- date: " + results.value("date", std::string("?")) + "\n";
  md += "- images " + std::to_string(results.value("width", 0)) + "×" + std::to_string(results.value("height", 0)) +
        "; times are medians (min–max shown) of " + std::to_string(results.value("repeats", 0)) + " renders after " +
        std::to_string(results.value("warmup", 0)) + " warm-up render(s)\n";
  md += "- *preprocessing* = the render's own preprocessing (classification table; fuzzy enhancement and its gradient "
        "table when enhanced) + for DAS the gradient table (eq. 10), which is built once per dataset outside the timed "
        "renders and counted here, as the paper's Table 1 counts it. *total* in the tables is the render call "
        "without that table.\n";
  md += "- quality: each image against the dataset+view reference (" + results.value("reference_description", std::string()) +
        "), 8-bit PNGs, whole image, as `dasray compare REF.png IMAGE.png`; difference images show |reference − image| "
        "luma × " + fmt(results.value("difference_gain", 0.0), "%g") + "\n";
  md += "- peak memory: the process's VmHWM during the last warm-up render (freed heap handed back and the mark "
        "reset through /proc/self/clear_refs first, so never during a timed render), which includes the loaded volume "
        "and gradient table\n\n";
  md += "## DAS against fixed-step sampling at equal PSNR\n\n";
  md += "The fixed-step time at DAS's PSNR is interpolated between the two fixed-step runs whose PSNRs bracket it "
        "(linear in PSNR on log time). `>`/`<`: DAS's PSNR is outside the fixed steps tested, so the nearest one "
        "bounds the speed-up. Speed-up > 1 means DAS is faster. The CPU-time column uses the process's CPU time per "
        "render (all threads), which other users of a shared machine disturb less than wall time.\n\n";
  md += verdict(results["equal_psnr"], runs);
  md += equal_psnr_table(results["equal_psnr"]);
  md += "## Per dataset and view\n\n";
  for (const json& d : results["datasets"]) {
    const std::string name = d["name"];
    md += "## " + name + (d.value("table", std::string()).empty() ? "" : " (" + d["table"].get<std::string>() + ")") + "\n\n";
    md += "`" + d["source"].get<std::string>() + "`";
    if (d.value("skipped", false)) {
      md += ": **skipped** (not found)\n\n";
      continue;
    }
    md += ", " + std::to_string(d["dims"][0].get<int>()) + "×" + std::to_string(d["dims"][1].get<int>()) + "×" +
          std::to_string(d["dims"][2].get<int>()) + ", transfer function " + d["transfer_function"].get<std::string>() +
          ", gradient table " + fmt(num(d, "gradient_table_ms")) + " ms (" + fmt(num(d, "gradient_table_mib")) +
          " MiB).";
    if (!d.value("note", std::string()).empty()) md += " " + d["note"].get<std::string>();
    md += "\n\n";
    std::vector<std::string> views;
    for (const json& r : runs)
      if (r["dataset"] == name && std::find(views.begin(), views.end(), r["view"]) == views.end())
        views.push_back(r["view"]);
    for (const std::string& view : views) md += view_section(runs, name, view);
  }
  return md;
}

}  // namespace dasray::cli
