// Metrics: hand-worked answers, the cross-check against scikit-image / SciPy values
// (tests/metrics_crosscheck/expected.json, from make_expected.py), and the CLI.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "dasray/error.h"
#include "dasray/image.h"
#include "dasray/metrics.h"
#include "test_support.h"

namespace dasray {
namespace {

const std::filesystem::path kCrosscheckDir = std::filesystem::path(DASRAY_TEST_DATA).parent_path() / "metrics_crosscheck";
constexpr double kInf = std::numeric_limits<double>::infinity();

GrayImage gray(int w, int h, std::vector<double> values) { return {w, h, std::move(values)}; }

GrayImage pattern(int w, int h) {
  GrayImage g{w, h, std::vector<double>(std::size_t(w) * h)};
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      g.values[std::size_t(y) * w + x] = 128.0 + 60.0 * std::sin(0.3 * x) * std::cos(0.2 * y) + (x * 7 + y * 13) % 11;
  return g;
}

GrayImage load(const std::string& name) { return to_gray(read_png(kCrosscheckDir / "images" / name)); }

std::string quote(const std::filesystem::path& p) { return "'" + p.string() + "'"; }

// --- Conversion and masks ---

TEST(MetricsGray, Bt601LumaIgnoresAlphaAndKeepsGray) {
  const Image8 rgba{2, 1, 4, {255, 0, 0, 7, 10, 20, 30, 255}};
  const GrayImage g = to_gray(rgba);
  EXPECT_DOUBLE_EQ(g.values[0], 0.299 * 255);
  EXPECT_DOUBLE_EQ(g.values[1], 0.299 * 10 + 0.587 * 20 + 0.114 * 30);
  const Image8 one{2, 1, 1, {3, 250}};
  EXPECT_EQ(to_gray(one).values, (std::vector<double>{3, 250}));
  const ImageF f{1, 1, 4, {1.0f, 1.0f, 1.0f, 1.0f}};
  EXPECT_NEAR(to_gray(f).values[0], 255.0, 1e-4);
  const Image8 two{1, 1, 2, {1, 2}};
  EXPECT_THROW(to_gray(two), Error);
}

TEST(MetricsMask, EitherImageAboveThresholdCounts) {
  const GrayImage a = gray(4, 1, {0, 0.4, 9, 0}), b = gray(4, 1, {0, 0.3, 0, 2});
  EXPECT_EQ(foreground_mask(a, b), (Mask{0, 0, 1, 1}));
  EXPECT_EQ(foreground_mask(a, b, 0.0, 5.0), (Mask{0, 0, 1, 0}));
}

// --- No-reference metrics ---

TEST(MetricsEntropy, TwoLevelHalfAndHalfIsOneBit) {
  const GrayImage g = gray(4, 2, {0, 255, 0, 255, 255, 0, 255, 0});
  EXPECT_DOUBLE_EQ(entropy(g), 1.0);
  EXPECT_DOUBLE_EQ(entropy(gray(3, 3, std::vector<double>(9, 42.0))), 0.0);
}

TEST(MetricsEntropy, TwoDimensionalByHand) {
  // Window means clipped at the border: 0, (0+0+255)/3 = 85, 170, 255 -> four distinct pairs.
  EXPECT_DOUBLE_EQ(entropy_2d(gray(4, 1, {0, 0, 255, 255})), 2.0);
  EXPECT_DOUBLE_EQ(entropy_2d(gray(3, 3, std::vector<double>(9, 42.0))), 0.0);
  // Two-level checkerboard 2x2: every window holds both levels equally -> mean 127.5 -> 128.
  EXPECT_DOUBLE_EQ(entropy_2d(gray(2, 2, {0, 255, 255, 0})), 1.0);
}

TEST(MetricsContrast, MeanTimesStandardDeviation) {
  const GrayImage g = gray(2, 2, {0, 100, 100, 0});
  EXPECT_DOUBLE_EQ(rms_contrast(g), 50.0);
  EXPECT_DOUBLE_EQ(contrast(g), 2500.0);
}

TEST(MetricsSharpness, RampHasItsSlope) {
  GrayImage g{5, 4, {}};
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 5; ++x) g.values.push_back(3.0 * x + 4.0 * y);
  EXPECT_DOUBLE_EQ(sharpness(g), 5.0);
  EXPECT_TRUE(std::isnan(sharpness(gray(3, 1, {1, 2, 3}))));
}

// --- Full-reference metrics ---

TEST(MetricsFullReference, IdenticalImages) {
  const GrayImage a = pattern(200, 180);
  EXPECT_EQ(mse(a, a), 0.0);
  EXPECT_EQ(psnr(a, a), kInf);
  EXPECT_EQ(snr(a, a), kInf);
  EXPECT_NEAR(ssim(a, a), 1.0, 1e-12);
  EXPECT_NEAR(ms_ssim(a, a), 1.0, 1e-12);
  EXPECT_NEAR(lcc(a, a), 1.0, 1e-12);
  EXPECT_NEAR(srocc(a, a), 1.0, 1e-12);
}

TEST(MetricsFullReference, ConstantImages) {
  const GrayImage c = gray(16, 16, std::vector<double>(256, 90.0)), p = pattern(16, 16);
  EXPECT_DOUBLE_EQ(ssim(c, c), 1.0);
  EXPECT_TRUE(std::isfinite(ssim(c, p)));
  EXPECT_TRUE(std::isnan(lcc(c, p)));
  EXPECT_TRUE(std::isnan(srocc(p, c)));
  const GrayImage black = gray(16, 16, std::vector<double>(256, 0.0));
  EXPECT_TRUE(std::isnan(snr(black, black)));
  EXPECT_EQ(snr(black, c), -kInf);
}

TEST(MetricsFullReference, GreyLevelShiftOfTwo) {
  GrayImage a = pattern(20, 20), b = a;
  for (double& v : b.values) v += 2.0;
  EXPECT_DOUBLE_EQ(mse(a, b), 4.0);
  EXPECT_DOUBLE_EQ(psnr(a, b), 10.0 * std::log10(255.0 * 255.0 / 4.0));
  EXPECT_NEAR(lcc(a, b), 1.0, 1e-12);
}

TEST(MetricsFullReference, TwoPixelSpatialShiftByHand) {
  // Rows 0,10,...,70 shifted right by 2 with zero fill: errors 0,10,20 x6 -> (100+6*400)/8.
  GrayImage a{8, 2, {}}, b{8, 2, {}};
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 8; ++x) {
      a.values.push_back(10.0 * x);
      b.values.push_back(x >= 2 ? 10.0 * (x - 2) : 0.0);
    }
  EXPECT_DOUBLE_EQ(mse(a, b), 312.5);
}

TEST(MetricsFullReference, SnrByHand) {
  const GrayImage a = gray(2, 1, {10, 10}), b = gray(2, 1, {9, 9});
  EXPECT_DOUBLE_EQ(snr(a, b), 20.0);  // 10 lg(200 / 2)
}

TEST(MetricsFullReference, SpearmanWithTiesByHand) {
  // Ranks (1, 2.5, 2.5, 4) vs (1, 3, 2, 4): r = 4.5 / sqrt(4.5 * 5) = sqrt(0.9).
  const GrayImage a = gray(4, 1, {1, 2, 2, 3}), b = gray(4, 1, {10, 30, 20, 40});
  EXPECT_NEAR(srocc(a, b), std::sqrt(0.9), 1e-15);
  const GrayImage c = gray(4, 1, {5, 3, 9, 1}), d = gray(4, 1, {1, 5, -7, 9});  // 11 - 2c
  EXPECT_NEAR(lcc(c, d), -1.0, 1e-15);
  EXPECT_NEAR(srocc(c, d), -1.0, 1e-15);
}

TEST(MetricsFullReference, MaskRestrictsPointwiseMetrics) {
  const GrayImage a = gray(4, 1, {0, 0, 10, 20}), b = gray(4, 1, {0, 0, 12, 20});
  const Mask m = foreground_mask(a, b);
  EXPECT_DOUBLE_EQ(mse(a, b, &m), 2.0);
  EXPECT_DOUBLE_EQ(mse(a, b), 1.0);
  const Mask none(4, 0);
  EXPECT_TRUE(std::isnan(mse(a, b, &none)));
  EXPECT_TRUE(std::isnan(psnr(a, b, &none)));
  EXPECT_TRUE(std::isnan(lcc(a, b, &none)));
}

TEST(MetricsFullReference, SizeChecks) {
  const GrayImage a = pattern(20, 20), b = pattern(20, 21);
  EXPECT_THROW(mse(a, b), Error);
  EXPECT_THROW(ssim(a, b), Error);
  EXPECT_THROW(ms_ssim(a, b), Error);
  try {
    lcc(a, b);
    FAIL() << "no throw";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "lcc: images are 20x20 and 20x21, expected the same size");
  }
  const GrayImage tiny = pattern(10, 30);
  EXPECT_TRUE(std::isnan(ssim(tiny, tiny)));
  const GrayImage small = pattern(175, 200);
  EXPECT_TRUE(std::isnan(ms_ssim(small, small)));
  EXPECT_FALSE(std::isnan(ms_ssim(pattern(176, 176), pattern(176, 176))));
}

// --- Cross-check against scikit-image / SciPy / the Python transcriptions ---

nlohmann::json read_expected() {
  std::ifstream in(kCrosscheckDir / "expected.json");
  EXPECT_TRUE(in) << "cannot open " << (kCrosscheckDir / "expected.json");
  return nlohmann::json::parse(in);
}

// Worst |ours - theirs| per metric, printed at the end for the record.
std::map<std::string, double>& max_diffs() {
  static std::map<std::string, double> diffs;
  return diffs;
}

void expect_agrees(const std::string& what, const std::string& metric, double ours, const nlohmann::json& theirs) {
  SCOPED_TRACE(what + " " + metric);
  if (theirs.is_null()) {
    EXPECT_TRUE(std::isnan(ours)) << ours;
    return;
  }
  if (theirs.is_string()) {
    EXPECT_EQ(ours, theirs.get<std::string>() == "inf" ? kInf : -kInf);
    return;
  }
  const double expected = theirs.get<double>();
  const double tolerance = metric == "ssim" || metric == "ms_ssim" ? 1e-4 : 1e-6;
  EXPECT_NEAR(ours, expected, tolerance);
  double& worst = max_diffs()[metric];
  worst = std::max(worst, std::abs(ours - expected));
}

TEST(MetricsCrosscheck, NoReferenceMetrics) {
  const nlohmann::json expected = read_expected();
  ASSERT_FALSE(expected["images"].empty());
  for (const auto& [name, values] : expected["images"].items()) {
    const GrayImage g = load(name);
    expect_agrees(name, "entropy", entropy(g), values["entropy"]);
    expect_agrees(name, "entropy_2d", entropy_2d(g), values["entropy_2d"]);
    expect_agrees(name, "contrast", contrast(g), values["contrast"]);
    expect_agrees(name, "rms_contrast", rms_contrast(g), values["rms_contrast"]);
    expect_agrees(name, "sharpness", sharpness(g), values["sharpness"]);
  }
}

TEST(MetricsCrosscheck, FullReferenceMetrics) {
  const nlohmann::json expected = read_expected();
  ASSERT_GE(expected["pairs"].size(), 8u);
  for (const auto& pair : expected["pairs"]) {
    const GrayImage a = load(pair["a"]), b = load(pair["b"]);
    const std::string what = pair["a"].get<std::string>() + " vs " + pair["b"].get<std::string>();
    const auto& full = pair["full"];
    expect_agrees(what, "mse", mse(a, b), full["mse"]);
    expect_agrees(what, "psnr", psnr(a, b), full["psnr"]);
    expect_agrees(what, "snr", snr(a, b), full["snr"]);
    expect_agrees(what, "lcc", lcc(a, b), full["lcc"]);
    expect_agrees(what, "srocc", srocc(a, b), full["srocc"]);
    expect_agrees(what, "ssim", ssim(a, b), full["ssim"]);
    expect_agrees(what, "ms_ssim", ms_ssim(a, b), full["ms_ssim"]);
    const Mask m = foreground_mask(a, b);
    EXPECT_EQ(std::count(m.begin(), m.end(), 1), pair["mask_pixels"].get<long>()) << what;
    const auto& masked = pair["masked"];
    expect_agrees(what + " masked", "mse", mse(a, b, &m), masked["mse"]);
    expect_agrees(what + " masked", "psnr", psnr(a, b, &m), masked["psnr"]);
    expect_agrees(what + " masked", "snr", snr(a, b, &m), masked["snr"]);
    expect_agrees(what + " masked", "lcc", lcc(a, b, &m), masked["lcc"]);
    expect_agrees(what + " masked", "srocc", srocc(a, b, &m), masked["srocc"]);
  }
  for (const auto& [metric, diff] : max_diffs()) std::printf("max |diff| %-13s %.3g\n", metric.c_str(), diff);
}

// --- CLI ---

TEST(MetricsCli, CompareJsonHasEveryKey) {
  const auto dir = kCrosscheckDir / "images";
  std::string out;
  ASSERT_EQ(test::run_cli("compare " + quote(dir / "g184x176_base.png") + " " + quote(dir / "g184x176_noise.png") +
                              " --json",
                          &out),
            0)
      << out;
  const auto j = nlohmann::json::parse(out);
  for (const char* key : {"entropy", "entropy_2d", "contrast", "rms_contrast", "sharpness", "mse", "psnr", "snr", "lcc",
                          "srocc", "ssim", "ms_ssim"})
    EXPECT_TRUE(j.contains(key) && j[key].is_number()) << key << " in " << out;
  EXPECT_EQ(j.size(), 12u);
  const auto expected = read_expected();
  for (const auto& pair : expected["pairs"]) {
    if (pair["b"] != "g184x176_noise.png") continue;
    EXPECT_NEAR(j["psnr"].get<double>(), pair["full"]["psnr"].get<double>(), 1e-9);
  }
}

TEST(MetricsCli, IdenticalAndConstantImages) {
  const auto dir = kCrosscheckDir / "images";
  std::string out;
  ASSERT_EQ(test::run_cli("compare " + quote(dir / "g64_const.png") + " " + quote(dir / "g64_const.png") +
                              " --json --mask --metrics psnr,lcc,ssim",
                          &out),
            0)
      << out;
  const auto j = nlohmann::json::parse(out);
  EXPECT_EQ(j.size(), 4u);  // psnr, lcc, ssim and the "nonfinite" flags
  EXPECT_TRUE(j["psnr"].is_null());  // non-finite values are all null, with their kind beside
  EXPECT_EQ(j["nonfinite"]["psnr"], "inf");
  EXPECT_EQ(j["nonfinite"]["lcc"], "nan");
  EXPECT_FALSE(j["nonfinite"].contains("ssim"));
  EXPECT_TRUE(j["lcc"].is_null());
  EXPECT_DOUBLE_EQ(j["ssim"].get<double>(), 1.0);
  ASSERT_EQ(test::run_cli("compare " + quote(dir / "g64_base.png") + " " + quote(dir / "g64_base.png"), &out), 0);
  EXPECT_NE(out.find("psnr          inf"), std::string::npos) << out;
  EXPECT_NE(out.find("ms_ssim       undefined"), std::string::npos) << out;
}

TEST(MetricsCli, MetricsCommand) {
  std::string out;
  ASSERT_EQ(test::run_cli("metrics " + quote(kCrosscheckDir / "images" / "rgb80x72_base.png") + " --json", &out), 0)
      << out;
  const auto j = nlohmann::json::parse(out);
  EXPECT_EQ(j.size(), 5u);
  const auto expected = read_expected()["images"]["rgb80x72_base.png"];
  for (const char* key : {"entropy", "entropy_2d", "contrast", "rms_contrast", "sharpness"})
    EXPECT_NEAR(j[key].get<double>(), expected[key].get<double>(), 1e-9) << key;
}

TEST(MetricsCli, DifferentSizesAreAnError) {
  const auto dir = kCrosscheckDir / "images";
  std::string out;
  EXPECT_EQ(test::run_cli("compare " + quote(dir / "g64_base.png") + " " + quote(dir / "rgb80x72_base.png"), &out), 1);
  EXPECT_NE(out.find("is 64x64 but"), std::string::npos) << out;
  EXPECT_NE(out.find("is 80x72: images must have the same size"), std::string::npos) << out;
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
}

TEST(MetricsCli, MissingOrUnreadableFile) {
  const auto dir = test::temp_dir();
  std::string out;
  EXPECT_EQ(test::run_cli("compare " + quote(dir / "nope.png") + " " + quote(dir / "nope.png"), &out), 1);
  EXPECT_NE(out.find("nope.png: cannot open for reading"), std::string::npos) << out;
  std::ofstream(dir / "junk.png") << "not a png";
  EXPECT_EQ(test::run_cli("metrics " + quote(dir / "junk.png"), &out), 1);
  EXPECT_NE(out.find("junk.png: not a readable PNG"), std::string::npos) << out;
}

TEST(MetricsCli, UnknownMetricIsAUsageError) {
  const auto img = kCrosscheckDir / "images" / "g64_base.png";
  std::string out;
  EXPECT_EQ(test::run_cli("compare " + quote(img) + " " + quote(img) + " --metrics psnr,fsim", &out), 2);
  EXPECT_NE(out.find("unknown metric 'fsim'"), std::string::npos) << out;
}

}  // namespace
}  // namespace dasray
