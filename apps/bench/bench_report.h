#pragma once
// What `dasray bench` concludes from its records: the equal-PSNR comparison of DAS with
// fixed-step sampling, and report.md laid out like the paper's Tables 1-4 and Figure 6.
#include <nlohmann/json.hpp>
#include <string>

namespace dasray::cli {

// For each DAS run (no distance function, no enhancement), the fixed-step time at the same
// PSNR, interpolated between the two fixed-step baselines (settings: only mode "fixed" and
// "step") whose PSNRs bracket it, linearly in PSNR on log time. Outside the baselines' range
// the nearest one gives a bound ("bound": "lower"/"upper" on the speed-up). One object per DAS
// run: dataset, view, config, psnr, das_ms, fixed_ms, speedup, fixed_step, bound, ...
nlohmann::json equal_psnr_comparison(const nlohmann::json& runs);

// report.md from results.json's object (runs, datasets, equal_psnr, machine, spec fields).
std::string bench_report_markdown(const nlohmann::json& results);

}  // namespace dasray::cli
