// Bench specs: every key lands in the right RenderParams field, and every mistake is refused
// with one line that names the field.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>

#include "bench_spec.h"
#include "dasray/error.h"
#include "test_support.h"

using dasray::Error;
using dasray::ErrorKind;
using dasray::RenderMode;
using dasray::cli::BenchSpec;
using dasray::cli::parse_bench_spec;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

json minimal() {
  return json::parse(R"({"datasets": [{"name": "p", "phantom": "sphere"}], "configs": [{"name": "das", "mode": "das"}]})");
}

BenchSpec parse(const json& doc) { return parse_bench_spec(doc, "/specs", "s.json"); }

// The spec is refused with a format error whose one-line message contains every `parts`.
void expect_refused(const json& doc, std::initializer_list<std::string> parts) {
  try {
    parse(doc);
    ADD_FAILURE() << "accepted: " << doc.dump();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::format) << e.what();
    const std::string message = e.what();
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    for (const std::string& part : parts) EXPECT_NE(message.find(part), std::string::npos) << message << " lacks " << part;
  }
}

}  // namespace

TEST(BenchSpec, MapsEveryKeyOntoRenderParams) {
  const json doc = json::parse(R"({
    "repeats": 3, "warmup": 0, "width": 64, "height": 48, "threads": 1, "difference_gain": 4,
    "datasets": [{"name": "ct", "path": "scans/ct.nrrd", "preset": "ct-bone", "isovalue": 300, "optional": true},
                 {"name": "abs", "path": "/data/x.mhd", "window": 100, "level": 50},
                 {"name": "p", "phantom": "shepp-logan", "phantom_size": 32}],
    "views": [{"name": "side", "view": "left", "azimuth": 20}, {"name": "top", "elevation": 45, "zoom": 2}],
    "reference": {"step": 0.05},
    "configs": [{"name": "das", "mode": "das", "d1": 0.5, "d2": 3, "d_material": 0, "distance": "f4",
                 "step_gradient": "trilinear", "max_iterations": 5, "epsilon": 0.02},
                {"name": "near", "mode": "fixed", "step": 0.25, "filter": "nearest", "early_termination": false,
                 "jitter": false, "shading": false, "enhance": true, "termination_opacity": 0.9}]})");
  const BenchSpec s = parse(doc);
  EXPECT_EQ(s.repeats, 3);
  EXPECT_EQ(s.warmup, 0);
  EXPECT_EQ(s.width, 64);
  EXPECT_EQ(s.height, 48);
  EXPECT_EQ(s.threads, 1);
  EXPECT_DOUBLE_EQ(s.difference_gain, 4);
  ASSERT_EQ(s.datasets.size(), 3u);
  EXPECT_EQ(s.datasets[0].path, fs::path("/specs/scans/ct.nrrd"));  // relative to the spec's folder
  EXPECT_TRUE(s.datasets[0].optional);
  EXPECT_EQ(s.datasets[0].tf.preset, "ct-bone");
  EXPECT_DOUBLE_EQ(s.datasets[0].isovalue, 300);
  EXPECT_EQ(s.datasets[1].path, fs::path("/data/x.mhd"));
  EXPECT_DOUBLE_EQ(s.datasets[1].tf.window, 100);
  EXPECT_DOUBLE_EQ(s.datasets[1].tf.level, 50);
  EXPECT_EQ(s.datasets[2].phantom, "shepp-logan");
  EXPECT_EQ(s.datasets[2].phantom_size, 32);
  ASSERT_EQ(s.views.size(), 2u);
  EXPECT_DOUBLE_EQ(s.views[0].camera.azimuth_deg, 110);  // the left preset (90) plus the offset
  EXPECT_DOUBLE_EQ(s.views[1].camera.elevation_deg, 45);
  EXPECT_DOUBLE_EQ(s.views[1].camera.zoom, 2);
  // The reference keeps its ground-truth defaults where the spec is silent.
  EXPECT_EQ(s.reference.params.mode, RenderMode::fixed);
  EXPECT_DOUBLE_EQ(s.reference.params.step_voxels, 0.05);
  EXPECT_FALSE(s.reference.params.early_termination);
  ASSERT_EQ(s.configs.size(), 2u);
  const dasray::RenderParams& das = s.configs[0].params;
  EXPECT_EQ(das.mode, RenderMode::das);
  EXPECT_FLOAT_EQ(das.das.d1, 0.5f);
  EXPECT_FLOAT_EQ(das.das.d2, 3.0f);
  EXPECT_FLOAT_EQ(das.das.d_material, 0.0f);
  EXPECT_FLOAT_EQ(das.das.epsilon, 0.02f);
  EXPECT_EQ(das.das.max_iterations, 5);
  EXPECT_EQ(das.das.step_gradient, dasray::Filter::trilinear);
  EXPECT_EQ(das.distance.fn, dasray::DistanceFunction::f4);
  EXPECT_TRUE(das.early_termination);  // RenderParams' default where the config is silent
  const dasray::RenderParams& near = s.configs[1].params;
  EXPECT_EQ(near.filter, dasray::Filter::nearest);
  EXPECT_DOUBLE_EQ(near.step_voxels, 0.25);
  EXPECT_FALSE(near.early_termination);
  EXPECT_FALSE(near.jitter);
  EXPECT_FALSE(near.shading.enabled);
  EXPECT_TRUE(near.enhance);
  EXPECT_DOUBLE_EQ(near.termination_opacity, 0.9);
  EXPECT_EQ(s.configs[1].settings["step"], 0.25);  // echoed for results.json
}

TEST(BenchSpec, DefaultsWhenOptionalPartsAreMissing) {
  const BenchSpec s = parse(minimal());
  EXPECT_EQ(s.repeats, 5);
  EXPECT_EQ(s.warmup, 1);
  ASSERT_EQ(s.views.size(), 1u);
  EXPECT_EQ(s.reference.params.mode, RenderMode::fixed);
  EXPECT_DOUBLE_EQ(s.reference.params.step_voxels, 0.1);
  EXPECT_FALSE(s.reference.params.early_termination);
  EXPECT_EQ(s.reference.params.filter, dasray::Filter::trilinear);
}

TEST(BenchSpec, RefusesMistakesWithTheFieldNamed) {
  json j = minimal();
  j["repeat"] = 3;
  expect_refused(j, {"s.json", "unknown key \"repeat\""});
  j = minimal();
  j["configs"][0]["stpe"] = 0.5;
  expect_refused(j, {"configs[0]", "stpe", "step"});
  j = minimal();
  j["configs"][0]["step"] = 0;
  expect_refused(j, {"configs[0].step", "outside"});
  j = minimal();
  j["configs"][0]["step"] = "fine";
  expect_refused(j, {"configs[0].step", "expected a number"});
  j = minimal();
  j["configs"][0]["mode"] = "sideways";
  expect_refused(j, {"configs[0].mode", "sideways"});
  j = minimal();
  j["configs"][0]["distance"] = "f9";
  expect_refused(j, {"configs[0].distance", "f9"});
  j = minimal();
  j["configs"].push_back(j["configs"][0]);
  expect_refused(j, {"configs", "'das' appears twice"});
  j = minimal();
  j["configs"][0]["name"] = "../das";
  expect_refused(j, {"configs[0].name", "letters"});
  j = minimal();
  j["configs"][0]["name"] = "reference";
  expect_refused(j, {"reference"});
  j = minimal();
  j["datasets"][0]["path"] = "x.nrrd";
  expect_refused(j, {"datasets[0]", "exactly one of"});
  j = minimal();
  j["datasets"][0]["phantom"] = "teapot";
  expect_refused(j, {"datasets[0].phantom", "teapot"});
  j = minimal();
  j["datasets"][0]["window"] = 100;
  expect_refused(j, {"datasets[0]", "\"window\" and \"level\""});
  j = minimal();
  j["datasets"] = json::array();
  expect_refused(j, {"datasets", "non-empty array"});
  j = minimal();
  j.erase("configs");
  expect_refused(j, {"missing \"configs\""});
  j = minimal();
  j["views"] = json::parse(R"([{"name": "v", "view": "sideways"}])");
  expect_refused(j, {"views[0].view", "sideways"});
  j = minimal();
  j["views"] = json::parse(R"([{"name": "v", "view": "superior", "elevation": 10}])");
  expect_refused(j, {"views[0].view", "elevation"});
  j = minimal();
  j["repeats"] = 2.5;
  expect_refused(j, {"repeats", "integer"});
  j = minimal();
  j["reference"] = 0.1;
  expect_refused(j, {"reference", "object"});
  expect_refused(json::array(), {"top level"});
}

TEST(BenchSpec, SharedPrefixResolvesToTheSharedDataFolder) {
  const fs::path dir = dasray::test::temp_dir();
  ASSERT_EQ(0, ::setenv("DASRAY_SHARED_DATA", dir.c_str(), 1));
  json j = minimal();
  j["datasets"][0] = {{"name", "ct"}, {"path", "shared:ct/ct.nhdr"}};
  const BenchSpec s = parse(j);
  EXPECT_EQ(s.datasets[0].path, dir / "ct/ct.nhdr");
  ::unsetenv("DASRAY_SHARED_DATA");
  // Without the variable: a shared/data folder beside the spec's folder or above it.
  fs::create_directories(dir / "shared" / "data");
  fs::create_directories(dir / "repo" / "bench");
  EXPECT_EQ(dasray::cli::shared_data_dir(dir / "repo" / "bench"), dir / "shared" / "data");
}

TEST(BenchSpec, LoadNamesTheFileOnErrors) {
  const fs::path dir = dasray::test::temp_dir();
  try {
    dasray::cli::load_bench_spec(dir / "missing.json");
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::io);
    EXPECT_NE(std::string(e.what()).find("missing.json"), std::string::npos);
  }
  std::ofstream(dir / "bad.json") << "{\"datasets\": [";
  try {
    dasray::cli::load_bench_spec(dir / "bad.json");
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::format);
    EXPECT_NE(std::string(e.what()).find("bad.json"), std::string::npos);
  }
}

TEST(BenchSpec, ShippedSpecsParse) {
  const BenchSpec builtin = dasray::cli::default_bench_spec();
  for (const auto& d : builtin.datasets) EXPECT_FALSE(d.phantom.empty()) << d.name << " needs data";
  EXPECT_GE(builtin.configs.size(), 10u);
  const BenchSpec paper = dasray::cli::load_bench_spec(fs::path(DASRAY_BENCH_SPECS) / "paper.json");
  EXPECT_EQ(paper.datasets.size(), 4u);  // the three real scans and the Shepp-Logan default render
  for (const auto& d : paper.datasets) EXPECT_TRUE(d.optional) << d.name;
  // The same configs in both, so phantom and real-scan numbers line up.
  ASSERT_EQ(paper.configs.size(), builtin.configs.size());
  for (std::size_t i = 0; i < paper.configs.size(); ++i) EXPECT_EQ(paper.configs[i].settings, builtin.configs[i].settings);
}

TEST(BenchSpec, ApplyConfigKeyIsTheOneMapping) {
  dasray::RenderParams p;
  dasray::cli::apply_config_key("d2", 4, p, "x");
  EXPECT_FLOAT_EQ(p.das.d2, 4.0f);
  EXPECT_THROW(dasray::cli::apply_config_key("d3", 4, p, "x"), Error);
  const auto names = dasray::cli::config_key_names();
  for (const char* key : {"mode", "step", "filter", "d1", "d2", "d_material", "distance", "early_termination", "enhance"})
    EXPECT_NE(std::find(names.begin(), names.end(), key), names.end()) << key;
}
