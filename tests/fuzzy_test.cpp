// Fuzzy enhancement: Pal-King membership, INT, the inverse, Huang-Wang threshold selection.
#include "dasray/fuzzy.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <tuple>
#include <type_traits>
#include <vector>

#include "dasray/error.h"

using namespace dasray;

namespace {

// Two noisy modes: `high` inside a centred ball of radius 0.35 n (about 18% of the voxels),
// `low` elsewhere; Gaussian noise of `sigma`, rounded and clamped for integer types.
struct Bimodal {
  Volume volume;
  std::vector<bool> upper;
};

Bimodal make_bimodal(std::int64_t n, ScalarType type, double low, double high, double sigma) {
  Bimodal b{Volume({n, n, n}, type), std::vector<bool>(static_cast<std::size_t>(n * n * n))};
  std::mt19937_64 rng(12345);
  const auto uniform = [&] { return (static_cast<double>(rng() >> 11) + 0.5) / 9007199254740992.0; };
  visit_scalar(type, [&](auto tag) {
    using T = decltype(tag);
    T* voxels = b.volume.data<T>();
    const double c = 0.5 * static_cast<double>(n - 1), r = 0.35 * static_cast<double>(n);
    for (std::int64_t k = 0; k < n; ++k)
      for (std::int64_t j = 0; j < n; ++j)
        for (std::int64_t i = 0; i < n; ++i) {
          const std::size_t idx = b.volume.index(i, j, k);
          const double dx = i - c, dy = j - c, dz = k - c;
          b.upper[idx] = dx * dx + dy * dy + dz * dz < r * r;
          const double noise =
              std::sqrt(-2 * std::log(uniform())) * std::cos(2 * std::numbers::pi * uniform());
          double v = (b.upper[idx] ? high : low) + sigma * noise;
          if constexpr (!std::is_floating_point_v<T>) {
            v = std::clamp(std::round(v), double(std::numeric_limits<T>::min()),
                           double(std::numeric_limits<T>::max()));
          }
          voxels[idx] = static_cast<T>(v);
        }
  });
  b.volume.update_range();
  return b;
}

// Mean voxel value of the upper (or lower) mode.
double mode_mean(const Bimodal& b, bool upper) {
  double sum = 0, count = 0;
  const Dims d = b.volume.dims();
  for (std::int64_t k = 0; k < d.z; ++k)
    for (std::int64_t j = 0; j < d.y; ++j)
      for (std::int64_t i = 0; i < d.x; ++i) {
        if (b.upper[b.volume.index(i, j, k)] != upper) continue;
        sum += b.volume.value_at(i, j, k);
        count += 1;
      }
  return sum / count;
}

Volume from_values(const std::vector<double>& values) {
  Volume v({static_cast<std::int64_t>(values.size()), 1, 1}, ScalarType::uint8);
  for (std::size_t i = 0; i < values.size(); ++i) v.set_value(static_cast<std::int64_t>(i), 0, 0, values[i]);
  v.update_range();
  return v;
}

}  // namespace

TEST(Fuzzy, IntensifyFixesEndsAndCrossoverAndIsMonotone) {
  EXPECT_EQ(intensify(0.0), 0.0);
  EXPECT_EQ(intensify(1.0), 1.0);
  EXPECT_EQ(intensify(0.5), 0.5);
  EXPECT_DOUBLE_EQ(intensify(0.25), 0.125);  // 2 * 0.25^2
  EXPECT_DOUBLE_EQ(intensify(0.75), 0.875);  // 1 - 2 * 0.25^2
  double previous = intensify(0.0);
  for (int i = 1; i <= 100000; ++i) {
    const double mu = intensify(i / 100000.0);
    ASSERT_GE(mu, previous) << "at mu = " << i / 100000.0;
    previous = mu;
  }
}

TEST(Fuzzy, MembershipHasItsCrossoverAtT) {
  // x_max = 255, T = 127.5, fe = 2: fd = 127.5 / (sqrt 2 - 1) = 307.812229...,
  // mu(0) = (1 + 255 / fd)^-2 = 0.299119... (Pal-King never reaches 0 at x_min).
  const double fd = crossover_fd(127.5, 255, 2);
  EXPECT_NEAR(fd, 307.81222920256954, 1e-9);
  EXPECT_DOUBLE_EQ(pal_king_membership(255, 255, fd, 2), 1.0);
  EXPECT_NEAR(pal_king_membership(127.5, 255, fd, 2), 0.5, 1e-15);
  EXPECT_NEAR(pal_king_membership(0, 255, fd, 2), 0.29911947447943626, 1e-12);
  EXPECT_NEAR(fuzzy_enhance_value(127.5, 0, 255, fd, 2, 3), 127.5, 1e-9);  // INT(0.5) = 0.5
}

TEST(Fuzzy, InverseInvertsTheMembership) {
  for (const double fe : {0.5, 1.0, 2.0, 4.0}) {
    for (const auto& [x_min, x_max, t] :
         {std::tuple{0.0, 255.0, 100.0}, std::tuple{-1024.0, 3071.0, -300.0}}) {
      const double fd = crossover_fd(t, x_max, fe);
      for (int i = 0; i <= 1000; ++i) {
        const double x = x_min + (x_max - x_min) * i / 1000.0;
        const double mu = pal_king_membership(x, x_max, fd, fe);
        ASSERT_NEAR(inverse_membership(mu, x_max, fd, fe), x, 1e-9) << "fe " << fe << " x " << x;
        ASSERT_NEAR(fuzzy_enhance_value(x, x_min, x_max, fd, fe, 0), x, 1e-9);
      }
    }
  }
}

TEST(Fuzzy, ThresholdOfHandMadeHistograms) {
  // {0, 0, 10}: the only split gives zero-spread classes; T midway in the gap [0.5, 9.5].
  const FuzzyResult two = fuzzy_threshold(from_values({0, 0, 10}));
  EXPECT_DOUBLE_EQ(two.threshold, 5.0);
  EXPECT_DOUBLE_EQ(two.fuzziness, 0.0);
  // {0, 1, 2, 10}, C = 10: the split {0,1,2}|{10} has u = 0.1, 0, 0.1, 0, so
  // E = 2 S(0.1) / (4 ln 2) with S(u) = ln(1 + u) - u / (1 + u) ln u, = 0.2197484934...;
  // the other splits are fuzzier. T midway in the gap [2.5, 9.5].
  const Volume four = from_values({0, 1, 2, 10});
  const FuzzyResult r = fuzzy_threshold(four);
  EXPECT_DOUBLE_EQ(r.threshold, 6.0);
  EXPECT_NEAR(r.fuzziness, 0.219748493460757, 1e-12);
  EXPECT_NEAR(fuzzy_entropy(four, 6.0), r.fuzziness, 1e-15);
  EXPECT_GT(fuzzy_entropy(four, 0.5), r.fuzziness);
  EXPECT_GT(fuzzy_entropy(four, 1.5), r.fuzziness);
}

TEST(Fuzzy, ThresholdFallsBetweenTheModes) {
  struct Case {
    ScalarType type;
    double low, high, sigma;
  };
  for (const Case& c :
       {Case{ScalarType::uint8, 60, 180, 12}, Case{ScalarType::int16, -800, 400, 60},
        Case{ScalarType::uint16, 1000, 30000, 800}, Case{ScalarType::float32, -2.5, 1.0, 0.2}}) {
    const Bimodal b = make_bimodal(32, c.type, c.low, c.high, c.sigma);
    const FuzzyResult r = fuzzy_threshold(b.volume);
    EXPECT_GT(r.threshold, c.low + 2 * c.sigma) << scalar_name(c.type);
    EXPECT_LT(r.threshold, c.high - 2 * c.sigma) << scalar_name(c.type);
    EXPECT_GT(r.fuzziness, 0.0);
    EXPECT_LT(r.fuzziness, 1.0);
    EXPECT_DOUBLE_EQ(select_fuzzy_threshold(b.volume), r.threshold);
    // Minimum fuzziness: moving T into either mode makes the split fuzzier.
    EXPECT_GT(fuzzy_entropy(b.volume, c.low), r.fuzziness);
    EXPECT_GT(fuzzy_entropy(b.volume, c.high), r.fuzziness);
  }
}

TEST(Fuzzy, EnhancementSpreadsTheModesAndKeepsTheType) {
  struct Case {
    ScalarType type;
    double low, high, sigma;
  };
  for (const Case& c : {Case{ScalarType::uint8, 60, 180, 12}, Case{ScalarType::int16, -800, 400, 60},
                        Case{ScalarType::float32, -2.5, 1.0, 0.2}}) {
    Bimodal b = make_bimodal(24, c.type, c.low, c.high, c.sigma);
    const double lower_before = mode_mean(b, false), upper_before = mode_mean(b, true);
    const double min_before = b.volume.value_min(), max_before = b.volume.value_max();
    const double t = select_fuzzy_threshold(b.volume);
    const FuzzyResult r = fuzzy_enhance(b.volume, {});
    EXPECT_DOUBLE_EQ(r.threshold, t);
    EXPECT_EQ(b.volume.type(), c.type);
    EXPECT_LT(mode_mean(b, false), lower_before) << scalar_name(c.type);
    EXPECT_GT(mode_mean(b, true), upper_before) << scalar_name(c.type);
    EXPECT_GE(b.volume.value_min(), min_before);  // range refreshed and never widened
    EXPECT_LE(b.volume.value_max(), max_before);
  }
}

TEST(Fuzzy, MoreIterationsMoreContrastAndZeroIsIdentity) {
  const Bimodal original = make_bimodal(16, ScalarType::int16, -800, 400, 60);
  Bimodal zero = original, one = original, three = original;
  fuzzy_enhance(zero.volume, {.fe = 2, .iterations = 0, .threshold = {}});
  fuzzy_enhance(one.volume, {.fe = 2, .iterations = 1, .threshold = {}});
  fuzzy_enhance(three.volume, {.fe = 2, .iterations = 3, .threshold = {}});
  EXPECT_TRUE(
      std::equal(zero.volume.bytes().begin(), zero.volume.bytes().end(), original.volume.bytes().begin()));
  EXPECT_GT(mode_mean(three, true) - mode_mean(three, false), mode_mean(one, true) - mode_mean(one, false));
}

TEST(Fuzzy, GivenThresholdIsTheFixedPoint) {
  Volume v({3, 1, 1}, ScalarType::int16);
  v.set_value(0, 0, 0, -1000);
  v.set_value(1, 0, 0, 0);
  v.set_value(2, 0, 0, 1000);
  v.update_range();
  const FuzzyResult r = fuzzy_enhance(v, {.fe = 2, .iterations = 2, .threshold = 0.0});
  EXPECT_EQ(r.threshold, 0.0);
  EXPECT_EQ(v.value_at(0, 0, 0), -1000);  // ends stay put: mu' <= mu(x_min) clamps to x_min
  EXPECT_EQ(v.value_at(1, 0, 0), 0);
  EXPECT_EQ(v.value_at(2, 0, 0), 1000);
}

TEST(Fuzzy, ConstantVolumeIsLeftAlone) {
  Volume v({4, 4, 4}, ScalarType::uint8);
  std::fill(v.data<std::uint8_t>(), v.data<std::uint8_t>() + 64, std::uint8_t{7});
  v.update_range();
  const FuzzyResult r = fuzzy_enhance(v, {});
  EXPECT_EQ(r.threshold, 7.0);
  EXPECT_EQ(r.fuzziness, 0.0);
  EXPECT_EQ(std::count(v.data<std::uint8_t>(), v.data<std::uint8_t>() + 64, 7), 64);
}

TEST(Fuzzy, RejectsBadParameters) {
  Volume v = from_values({0, 50, 100});
  const auto message = [&](const FuzzyParams& p) {
    try {
      fuzzy_enhance(v, p);
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::argument);
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message({.fe = 0, .iterations = 1, .threshold = {}}),
            "fuzzy enhancement: fe is 0.000000, expected a finite value > 0");
  EXPECT_EQ(message({.fe = NAN, .iterations = 1, .threshold = {}}).substr(0, 24), "fuzzy enhancement: fe is");
  EXPECT_EQ(message({.fe = 2, .iterations = -1, .threshold = {}}),
            "fuzzy enhancement: iterations is -1, expected >= 0");
  EXPECT_EQ(message({.fe = 2, .iterations = 1, .threshold = 100.0}),
            "fuzzy enhancement: threshold 100.000000 is not inside the data range (0.000000, 100.000000)");
  EXPECT_EQ(v.value_at(1, 0, 0), 50);  // untouched after the errors
}

TEST(Fuzzy, RejectsNonFiniteFloats) {
  Volume v({2, 1, 1}, ScalarType::float32);
  v.data<float>()[1] = NAN;
  EXPECT_THROW(fuzzy_threshold(v), Error);
}

TEST(Fuzzy, CtSizedInt16IsFast) {
  Bimodal b = make_bimodal(256, ScalarType::int16, -800, 400, 60);
  const auto start = std::chrono::steady_clock::now();
  const FuzzyResult r = fuzzy_enhance(b.volume, {});
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  RecordProperty("fuzzy_enhance_256_int16_s", std::to_string(seconds));
  std::printf("fuzzy_enhance 256^3 int16: %.3f s, T = %.1f\n", seconds, r.threshold);
  EXPECT_GT(r.threshold, -800 + 120);
  EXPECT_LT(r.threshold, 400 - 120);
}
