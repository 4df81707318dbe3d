// The metric names and their JSON form (apps/common/metric_names.h): the list parser, and
// put_metric/get_metric, which must bring back +inf, -inf and NaN from JSON that has none.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "metric_names.h"
#include "io_test_support.h"

namespace dasray::cli {
namespace {

using Names = std::vector<std::string>;

TEST(MetricNames, ListsParseInOrderWithoutRepeatsAndUnknownNamesAreUsageErrors) {
  EXPECT_EQ(parse_metric_list("all"), all_metric_names());
  EXPECT_EQ(all_metric_names().size(), 12u);
  EXPECT_EQ(no_reference_metric_names(), (Names{"entropy", "entropy_2d", "contrast", "rms_contrast", "sharpness"}));
  EXPECT_EQ(parse_metric_list("ssim,psnr,ssim"), (Names{"ssim", "psnr"}));
  for (const std::string bad : {"", "psnr,", "PSNR", "psnr,,ssim", "all,psnr"}) {
    const Error e = test::error_from([&] { parse_metric_list(bad); });
    EXPECT_EQ(e.kind(), ErrorKind::argument) << bad;
    EXPECT_NE(std::string(e.what()).find("--metrics: unknown metric '"), std::string::npos) << e.what();
  }
}

template <class Json>
void round_trip() {
  Json j = Json::object();
  const double inf = std::numeric_limits<double>::infinity();
  put_metric(j, "psnr", inf);
  put_metric(j, "neg", -inf);
  put_metric(j, "lcc", std::nan(""));
  put_metric(j, "ssim", 0.25);
  // JSON text has no infinity: each non-finite value is null plus its kind under "nonfinite".
  const Json back = Json::parse(j.dump());
  EXPECT_TRUE(back["psnr"].is_null());
  EXPECT_EQ(back["nonfinite"]["psnr"], "inf");
  EXPECT_EQ(back["nonfinite"]["neg"], "-inf");
  EXPECT_EQ(back["nonfinite"]["lcc"], "nan");
  EXPECT_FALSE(back["nonfinite"].contains("ssim"));
  EXPECT_EQ(get_metric(back, "psnr"), inf);
  EXPECT_EQ(get_metric(back, "neg"), -inf);
  EXPECT_TRUE(std::isnan(get_metric(back, "lcc")));
  EXPECT_EQ(get_metric(back, "ssim"), 0.25);
  EXPECT_TRUE(std::isnan(get_metric(back, "absent")));
  // A null with no kind recorded (another writer's JSON) reads as undefined, not 0.
  EXPECT_TRUE(std::isnan(get_metric(Json::parse(R"({"mse": null})"), "mse")));
  EXPECT_TRUE(std::isnan(get_metric(Json::parse(R"({"mse": "high"})"), "mse")));
}

TEST(MetricNames, NonFiniteValuesSurviveJsonForBothJsonTypes) {
  round_trip<nlohmann::json>();
  round_trip<nlohmann::ordered_json>();
}

}  // namespace
}  // namespace dasray::cli
