// dasray bench end to end on a tiny phantom spec: the files it promises exist and results.json
// carries the keys of `dasray render --json` and `dasray compare --json`.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>

#include <nlohmann/json.hpp>

#include "dasray/image.h"
#include "test_support.h"

using dasray::test::run_cli;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

const char* kTinySpec = R"({
  "repeats": 2, "warmup": 0, "width": 48, "height": 40,
  "datasets": [{"name": "ball", "phantom": "sphere", "phantom_size": 24},
               {"name": "absent", "path": "no/such/scan.nrrd", "optional": true}],
  "views": [{"name": "front"}],
  "configs": [{"name": "das", "mode": "das"}, {"name": "fixed-1", "mode": "fixed", "step": 1},
              {"name": "fixed-0.25", "mode": "fixed", "step": 0.25}]})";

fs::path write_spec(const fs::path& dir, const std::string& text) {
  const fs::path path = dir / "spec.json";
  std::ofstream(path) << text;
  return path;
}

json read_json(const fs::path& path) {
  std::ifstream in(path);
  return json::parse(in);
}

}  // namespace

TEST(CliBench, RunsATinySpecAndWritesEveryOutput) {
  const fs::path dir = dasray::test::temp_dir();
  const fs::path out = dir / "out";
  std::string text;
  ASSERT_EQ(0, run_cli("bench --no-plots --spec '" + write_spec(dir, kTinySpec).string() + "' --out '" + out.string() + "'",
                       &text))
      << text;
  EXPECT_NE(text.find("skipping dataset 'absent'"), std::string::npos) << text;  // optional and missing
  // The reference, then the three configs taking turns: one warm-up round (it measures the peak
  // memory, so a spec without warm-up gets one), then each of the two repeats.
  EXPECT_NE(text.find("[ 1/10] ball/front/reference: ETA"), std::string::npos) << text;
  EXPECT_NE(text.find("[ 2/10] ball/front/das (warm-up): ETA"), std::string::npos) << text;
  EXPECT_NE(text.find("[ 5/10] ball/front/das (repeat 1/2): ETA"), std::string::npos) << text;
  EXPECT_NE(text.find("[10/10] ball/front/fixed-0.25 (repeat 2/2): ETA"), std::string::npos) << text;

  const json r = read_json(out / "results.json");
  ASSERT_EQ(r["runs"].size(), 4u);  // the reference + three configs
  EXPECT_TRUE(r["runs"][0]["reference"].get<bool>());
  for (const json& run : r["runs"]) {
    for (const char* key : {"rays", "samples", "samples_per_ray", "terminated_early", "bisection_iterations",
                            "times_ms", "mode", "step", "output", "entropy", "contrast", "sharpness"})
      EXPECT_TRUE(run.contains(key)) << run["config"] << " lacks " << key;
    for (const char* stage : {"preprocess", "sampling", "drawing", "total"})
      EXPECT_TRUE(run["times_ms"].contains(stage)) << stage;
    EXPECT_TRUE(fs::exists(out / run["output"].get<std::string>())) << run["output"];
  }
  for (std::size_t i = 1; i < 4; ++i) {
    const json& run = r["runs"][i];
    for (const char* key : {"psnr", "ssim", "ms_ssim", "lcc", "srocc", "snr", "mse", "times_ms_min", "times_ms_max",
                            "peak_memory_mib", "terminated_early_fraction", "difference_image"})
      EXPECT_TRUE(run.contains(key)) << run["config"] << " lacks " << key;
    EXPECT_EQ(run["repeats"].get<int>(), 2);
    EXPECT_LE(run["times_ms_min"]["total"].get<double>(), run["times_ms"]["total"].get<double>());
    EXPECT_LE(run["times_ms"]["total"].get<double>(), run["times_ms_max"]["total"].get<double>());
    EXPECT_GT(run["samples_per_ray"].get<double>(), 0);
    EXPECT_TRUE(fs::exists(out / run["difference_image"].get<std::string>()));
    EXPECT_TRUE(run["ms_ssim"].is_null());  // 48x40 is under MS-SSIM's 176 px: undefined, as compare prints it
  }
  // Finer fixed steps come closer to the fixed-0.1 reference, and every config is close to it.
  const auto psnr = [&](std::size_t i) { return r["runs"][i]["psnr"].get<double>(); };
  EXPECT_GT(psnr(3), psnr(2));
  for (std::size_t i = 1; i < 4; ++i) EXPECT_GT(psnr(i), 25.0) << r["runs"][i]["config"];
  EXPECT_GT(r["runs"][1]["gradient_table_ms"].get<double>(), 0);  // DAS: built once, reported
  EXPECT_EQ(r["runs"][2]["gradient_table_ms"].get<double>(), 0);
  ASSERT_EQ(r["equal_psnr"].size(), 1u);
  EXPECT_EQ(r["equal_psnr"][0]["config"], "das");
  EXPECT_TRUE(r["equal_psnr"][0].contains("speedup"));
  EXPECT_TRUE(r["datasets"][1]["skipped"].get<bool>());

  const dasray::Image8 diff = dasray::read_png(out / "images/ball/front/das_diff.png");
  EXPECT_EQ(diff.width, 48);
  EXPECT_EQ(diff.height, 40);
  std::ifstream report(out / "report.md");
  const std::string md((std::istreambuf_iterator<char>(report)), {});
  for (const char* part : {"Time per stage", "Table 2", "Figure 6", "equal PSNR", "`fixed-0.25`"})
    EXPECT_NE(md.find(part), std::string::npos) << part;

  // The report can be rewritten from results.json alone, without rendering.
  const fs::path again = dir / "again";
  ASSERT_EQ(0, run_cli("bench --no-plots --from-results '" + (out / "results.json").string() + "' --out '" +
                           again.string() + "'",
                       &text))
      << text;
  std::ifstream rewritten(again / "report.md");
  EXPECT_EQ(std::string((std::istreambuf_iterator<char>(rewritten)), {}), md);
  EXPECT_EQ(read_json(again / "results.json"), r);
}

TEST(CliBench, ABadSpecFailsBeforeWritingAnything) {
  const fs::path dir = dasray::test::temp_dir();
  const fs::path out = dir / "out";
  std::string text;
  json spec = json::parse(kTinySpec);
  spec["configs"][0]["d2"] = -1;
  EXPECT_EQ(1, run_cli("bench --spec '" + write_spec(dir, spec.dump()).string() + "' --out '" + out.string() + "'", &text));
  EXPECT_NE(text.find("configs[0].d2"), std::string::npos) << text;
  EXPECT_FALSE(fs::exists(out));
  // A required dataset that is missing stops the run before any render.
  spec = json::parse(kTinySpec);
  spec["datasets"][1]["optional"] = false;
  EXPECT_EQ(1, run_cli("bench --spec '" + write_spec(dir, spec.dump()).string() + "' --out '" + out.string() + "'", &text));
  EXPECT_NE(text.find("scan.nrrd"), std::string::npos) << text;
  EXPECT_FALSE(fs::exists(out / "results.json"));
  EXPECT_EQ(2, run_cli("bench --repeats 0", &text));
}

TEST(CliBench, PlotsWhenMatplotlibIsInstalled) {
  if (std::system("/usr/bin/python3 -c 'import matplotlib' >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "/usr/bin/python3 has no matplotlib (apt-get install python3-matplotlib): skipping the plots";
  const fs::path dir = dasray::test::temp_dir();
  const fs::path out = dir / "out";
  std::string text;
  ASSERT_EQ(0, run_cli("bench --spec '" + write_spec(dir, kTinySpec).string() + "' --out '" + out.string() + "'", &text))
      << text;
  for (const char* plot : {"plots/times.png", "plots/pareto.png"}) {
    ASSERT_TRUE(fs::exists(out / plot)) << plot;
    EXPECT_GT(dasray::read_png(out / plot).width, 100);
  }
}
