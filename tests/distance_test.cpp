// Distance functions (eq. 15-19): step exact at k, f1-f4 by hand, weights in range, parsing.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "dasray/distance_function.h"
#include "dasray/error.h"
#include "error_support.h"

using namespace dasray;

namespace {

constexpr DistanceFunction kAll[] = {DistanceFunction::none, DistanceFunction::step, DistanceFunction::f1,
                                     DistanceFunction::f2,   DistanceFunction::f3,   DistanceFunction::f4};

DistanceParams plain(DistanceFunction fn) { return {.fn = fn, .k = 0.5, .high = 1.0, .low = 0.0}; }

using test::argument_error_of;

}  // namespace

TEST(Distance, NoneIsOne) {
  for (int i = 0; i <= 1000; ++i) EXPECT_EQ(distance_weight({}, i / 1000.0), 1.0f);
}

TEST(Distance, StepIsExactAtK) {
  const DistanceParams p{.fn = DistanceFunction::step, .k = 0.25, .high = 0.9, .low = 0.2};
  EXPECT_EQ(distance_weight(p, 0.25), 0.2f);                       // s = k is already far
  EXPECT_EQ(distance_weight(p, std::nextafter(0.25, 0.0)), 0.9f);  // just below k is near
  EXPECT_EQ(distance_weight(p, 0.0), 0.9f);
  EXPECT_EQ(distance_weight(p, 1.0), 0.2f);
  EXPECT_EQ(distance_weight({.fn = DistanceFunction::step}, 0.5), 0.3f);  // defaults k 0.5, low 0.3
  EXPECT_EQ(distance_weight({.fn = DistanceFunction::step}, 0.4999), 1.0f);
}

TEST(Distance, FunctionValuesByHand) {
  using enum DistanceFunction;
  // f1(26) = 26; f2(26) = 26^4 = 456976; f3(26) = 26^2 - 10 cos(52 pi) + 10 = 676;
  // f3(0.5) = 0.25 - 10 cos(pi) + 10 = 20.25; f3(0) = 0 - 10 + 10 = 0.
  EXPECT_DOUBLE_EQ(distance_function_value(f1, 26), 26);
  EXPECT_DOUBLE_EQ(distance_function_value(f2, 26), 456976);
  EXPECT_NEAR(distance_function_value(f3, 26), 676, 1e-9);
  EXPECT_NEAR(distance_function_value(f3, 0.5), 20.25, 1e-12);
  EXPECT_NEAR(distance_function_value(f3, 0), 0, 1e-12);
  // f4 at an integer r: cos(2 pi r) = 1, so -e/30 + e - e 29/30 cancels and
  // f4(r) = 20 (1 - exp(-0.2 r / sqrt 30)); f4(26) = 20 (1 - exp(-0.949342...)) = 12.260427...
  // f4(0.5): cos = -1, f4 = 20 (1 - exp(-0.1 / sqrt 30)) + (e - 1/e) / 30 = 0.440181978...
  EXPECT_NEAR(distance_function_value(f4, 0), 0, 1e-14);
  EXPECT_NEAR(distance_function_value(f4, 26), 12.260427084434628, 1e-9);
  EXPECT_NEAR(distance_function_value(f4, 0.5), 0.44018197834482814, 1e-12);
  // Maxima on [0, 52]: 52, 52^4, f3(52) = 2704; f4 from a 1e-5 scan in Python (r = 51.667).
  EXPECT_EQ(distance_function_max(f1), 52);
  EXPECT_EQ(distance_function_max(f2), 7311616);
  EXPECT_EQ(distance_function_max(f3), 2704);
  EXPECT_NEAR(distance_function_max(f4), 17.038665158229342, 1e-7);
}

TEST(Distance, WeightsByHand) {
  using enum DistanceFunction;
  // s = 0.5 -> ||x|| = 26. high 1, low 0: w = 1 - f / f_max.
  EXPECT_FLOAT_EQ(distance_weight(plain(f1), 0.5), 0.5f);
  EXPECT_FLOAT_EQ(distance_weight(plain(f2), 0.5), 0.9375f);  // 1 - 1/16
  EXPECT_FLOAT_EQ(distance_weight(plain(f3), 0.5), 0.75f);    // 1 - 676 / 2704
  EXPECT_FLOAT_EQ(distance_weight(plain(f4), 0.5), float(1 - 12.260427084434628 / 17.038665158229342));
  // Defaults high 1, low 0.3: w = 1 - 0.7 f / f_max; f2 at s = 0.5: 1 - 0.7 / 16 = 0.95625.
  EXPECT_FLOAT_EQ(distance_weight({.fn = f2}, 0.5), 0.95625f);
  EXPECT_FLOAT_EQ(distance_weight({.fn = f1}, 1.0), 0.3f);
  for (const DistanceFunction fn : {f1, f2, f3, f4}) EXPECT_EQ(distance_weight({.fn = fn}, 0.0), 1.0f);
}

TEST(Distance, FiniteAndInRangeOnAFineGrid) {
  for (const DistanceFunction fn : kAll) {
    for (const DistanceParams& p :
         {DistanceParams{.fn = fn}, plain(fn), DistanceParams{.fn = fn, .k = 0.1, .high = 0.2, .low = 0.9}}) {
      const float lo = float(std::min(p.low, p.high)), hi = float(std::max(p.low, p.high));
      for (int i = 0; i <= 200000; ++i) {
        const double s = i / 200000.0;
        ASSERT_TRUE(std::isfinite(distance_function_value(fn, 52 * s)));
        const float w = distance_weight(p, s);
        ASSERT_TRUE(std::isfinite(w)) << distance_function_name(fn) << " s " << s;
        ASSERT_GE(w, 0.0f);
        ASSERT_LE(w, 1.0f);
        if (fn != DistanceFunction::none) {
          ASSERT_GE(w, lo) << distance_function_name(fn) << " s " << s;
          ASSERT_LE(w, hi) << distance_function_name(fn) << " s " << s;
        }
      }
    }
  }
}

TEST(Distance, OutOfRangeDistancesClamp) {
  EXPECT_EQ(distance_weight(plain(DistanceFunction::f1), -1.0), 1.0f);
  EXPECT_EQ(distance_weight(plain(DistanceFunction::f1), NAN), 1.0f);
  EXPECT_EQ(distance_weight(plain(DistanceFunction::f1), 7.0), 0.0f);
  EXPECT_DOUBLE_EQ(normalised_distance(5, 10), 0.5);
  EXPECT_EQ(normalised_distance(-1, 10), 0.0);
  EXPECT_EQ(normalised_distance(20, 10), 1.0);
  EXPECT_EQ(normalised_distance(3, 0), 0.0);
}

TEST(Distance, ParsesNamesAndRejectsOthers) {
  for (const DistanceFunction fn : kAll) EXPECT_EQ(parse_distance_function(distance_function_name(fn)), fn);
  EXPECT_EQ(argument_error_of([] { parse_distance_function("F5"); }),
            "unknown distance function 'F5': expected one of none, step, f1, f2, f3, f4");
}

TEST(Distance, ValidatesParameters) {
  EXPECT_NO_THROW(validate_distance_params({}));
  EXPECT_EQ(argument_error_of([] { validate_distance_params({.k = 1.5}); }),
            "distance-k is 1.500000, expected a value in [0, 1]");
  EXPECT_EQ(argument_error_of([] { validate_distance_params({.high = -0.1}); }),
            "distance-high is -0.100000, expected a value in [0, 1]");
  EXPECT_EQ(argument_error_of([] { validate_distance_params({.low = NAN}); }).substr(0, 15), "distance-low is");
}
