// Phantoms: hand-computed values of the Shepp–Logan head and Marschner–Lobb signal, shapes.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <numbers>
#include <set>
#include <string>

#include "dasray/phantom.h"

namespace dasray {
namespace {

// Runs fn, expecting Error of `kind` whose message contains `needle`.
template <class Fn>
void expect_error(Fn&& fn, ErrorKind kind, const std::string& needle) {
  try {
    fn();
    ADD_FAILURE() << "expected an error mentioning '" << needle << "'";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), kind);
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

// n = 129 puts a voxel at every multiple of 1/64 in phantom units: index = 64 + 64 * coord,
// except y, which runs anterior (phantom +y) to posterior: j = 64 - 64 * y.
constexpr int kN = 129;
constexpr std::int64_t kMid = 64;

class SheppLogan : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { head_ = new Volume(make_shepp_logan(kN)); }
  static void TearDownTestSuite() { delete head_; }
  // HU at phantom coordinates given in 64ths.
  static double hu(int x64, int y64, int z64) { return head_->value_at(kMid + x64, kMid - y64, kMid + z64); }
  static Volume* head_;
};
Volume* SheppLogan::head_ = nullptr;

TEST_F(SheppLogan, DimsTypeSpacingAndCentredOrigin) {
  EXPECT_EQ(head_->dims(), (Dims{kN, kN, kN}));
  EXPECT_EQ(head_->type(), ScalarType::int16);
  EXPECT_EQ(head_->spacing_mm().x, 1.0);
  EXPECT_EQ(head_->spacing_mm().z, 1.0);
  EXPECT_EQ(head_->origin_mm().x, -64.0);
  EXPECT_EQ(head_->origin_mm().y, -64.0);
  EXPECT_EQ(head_->origin_mm().z, -64.0);
}

TEST_F(SheppLogan, RangeIsAirToSkull) {
  EXPECT_EQ(head_->value_min(), -1000.0);
  EXPECT_EQ(head_->value_max(), 1000.0);
}

TEST_F(SheppLogan, CentreIsBrain) {
  // Inside ellipsoids 1 and 2 only: 1000 * (2 - 0.98 - 1) = 20.
  EXPECT_NEAR(hu(0, 0, 0), 20, 15);
  EXPECT_EQ(hu(0, 0, 0), 20);
}

TEST_F(SheppLogan, OutsideTheHeadIsAir) {
  EXPECT_EQ(head_->value_at(0, 0, 0), -1000);
  EXPECT_EQ(head_->value_at(kN - 1, kN - 1, kN - 1), -1000);
  EXPECT_EQ(hu(0, 0, 64), -1000);  // z = 1 is above c = .81
  EXPECT_EQ(hu(46, 0, 0), -1000);  // x = .72 is beyond a = .69
}

TEST_F(SheppLogan, SkullShellIsBone) {
  // Top of the head: z = .797 is inside c = .81 but outside the inner c = .78.
  EXPECT_EQ(hu(0, 0, 51), 1000);
  // Side: x = .672 is inside a = .69 but outside the inner a = .6624.
  EXPECT_EQ(hu(43, 0, 0), 1000);
  EXPECT_EQ(hu(-43, 0, 0), 1000);
}

TEST_F(SheppLogan, FrontalBoneIsThickerAndAnterior) {
  // The inner ellipsoid sits at y0 = -.0184, so at |y| = .875 the front (+y) is still bone
  // (.875 + .0184 > .874) while the back is brain. Phantom +y must be anterior (low j).
  EXPECT_EQ(hu(0, 56, 0), 1000);
  EXPECT_EQ(hu(0, -56, 0), 20);
  EXPECT_EQ(head_->value_at(kMid, 8, kMid), 1000);
}

TEST_F(SheppLogan, VentriclesAreWater) {
  // Near the ventricle centres (+-.22, 0, 0): 2 - .98 - .02 = 1, so 0 HU.
  EXPECT_EQ(hu(14, 0, 0), 0);
  EXPECT_EQ(hu(-14, 0, 0), 0);
}

TEST_F(SheppLogan, SmallFeaturesAre30) {
  EXPECT_EQ(hu(0, 22, -10), 30);  // the x0 = .35 ellipsoid, near (0, .35, -.15)
  EXPECT_EQ(hu(0, 6, 16), 30);    // near (0, .1, .25)
  EXPECT_EQ(hu(0, -6, 16), 30);   // near (0, -.1, .25)
  EXPECT_EQ(hu(0, -39, 0), 30);   // near (0, -.606, 0)
}

TEST_F(SheppLogan, LeftRightAsymmetricAtTheVentricles) {
  // At x = -.344 the wide (a = .16) ventricle still covers the voxel; at +.344 the narrow
  // (a = .11) one does not.
  EXPECT_EQ(hu(-22, 0, 0), 0);
  EXPECT_EQ(hu(22, 0, 0), 20);
}

TEST_F(SheppLogan, MirrorSymmetricAboveTheFeatures) {
  // At z = .59 only the two centred head ellipsoids remain: the slice mirrors exactly in x.
  const std::int64_t k = kMid + 38;
  int brain = 0;
  for (std::int64_t j = 0; j < kN; ++j) {
    for (std::int64_t i = 0; i < kN; ++i) {
      ASSERT_EQ(head_->value_at(i, j, k), head_->value_at(kN - 1 - i, j, k)) << i << ", " << j;
      brain += head_->value_at(i, j, k) == 20;
    }
  }
  EXPECT_GT(brain, 1000);
}

TEST_F(SheppLogan, OnlyTheExpectedTissueValues) {
  // Sums of the densities that can overlap; 10 is a ventricle touching the x0 = .35 ellipsoid.
  const std::set<double> allowed = {-1000, 0, 10, 20, 30, 1000};
  for (std::int64_t k = 0; k < kN; k += 3)
    for (std::int64_t j = 0; j < kN; ++j)
      for (std::int64_t i = 0; i < kN; ++i)
        ASSERT_TRUE(allowed.count(head_->value_at(i, j, k))) << head_->value_at(i, j, k);
}

// Independent per-voxel oracle: the table and containment test written out directly.
double oracle_density(double x, double y, double z, double* closest_to_boundary) {
  struct Row {
    double density, a, b, c, x0, y0, z0, phi, theta, psi;
  };
  const Row rows[] = {
      {2, .69, .92, .81, 0, 0, 0, 0, 0, 0},         {-.98, .6624, .874, .78, 0, -.0184, 0, 0, 0, 0},
      {-.02, .11, .31, .22, .22, 0, 0, -18, 0, 10}, {-.02, .16, .41, .28, -.22, 0, 0, 18, 0, 10},
      {.01, .21, .25, .41, 0, .35, -.15, 0, 0, 0},  {.01, .046, .046, .05, 0, .1, .25, 0, 0, 0},
      {.01, .046, .046, .05, 0, -.1, .25, 0, 0, 0}, {.01, .046, .023, .05, -.08, -.605, 0, 0, 0, 0},
      {.01, .023, .023, .02, 0, -.606, 0, 0, 0, 0}, {.01, .023, .046, .02, .06, -.605, 0, 0, 0, 0},
  };
  double density = 0;
  for (const Row& e : rows) {
    const double d = std::numbers::pi / 180;
    const double cf = std::cos(e.phi * d), sf = std::sin(e.phi * d), ct = std::cos(e.theta * d),
                 st = std::sin(e.theta * d), cp = std::cos(e.psi * d), sp = std::sin(e.psi * d);
    const double px = x - e.x0, py = y - e.y0, pz = z - e.z0;
    const double qx = (cp * cf - ct * sf * sp) * px + (cp * sf + ct * cf * sp) * py + sp * st * pz;
    const double qy = (-sp * cf - ct * sf * cp) * px + (-sp * sf + ct * cf * cp) * py + cp * st * pz;
    const double qz = st * sf * px - st * cf * py + ct * pz;
    const double f = qx * qx / (e.a * e.a) + qy * qy / (e.b * e.b) + qz * qz / (e.c * e.c);
    *closest_to_boundary = std::min(*closest_to_boundary, std::abs(f - 1));
    if (f <= 1) density += e.density;
  }
  return density;
}

TEST(SheppLoganOracle, MatchesPerVoxelContainmentAtEvenSize) {
  const int n = 48;
  const Volume head = make_shepp_logan(n);
  int checked = 0;
  for (std::int64_t k = 0; k < n; ++k) {
    for (std::int64_t j = 0; j < n; ++j) {
      for (std::int64_t i = 0; i < n; ++i) {
        auto coord = [&](std::int64_t v) { return -1 + 2.0 * static_cast<double>(v) / (n - 1); };
        double margin = 1;
        const double density = oracle_density(coord(i), -coord(j), coord(k), &margin);
        if (margin < 1e-9) continue;  // on a surface, rounding decides
        ASSERT_EQ(head.value_at(i, j, k), std::lround(1000 * (density - 1))) << i << ", " << j << ", " << k;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, n * n * n - 100);
}

TEST(SheppLoganOracle, SmallestSizeWorks) {
  const Volume head = make_shepp_logan(2);
  EXPECT_EQ(head.value_min(), -1000);  // the 8 corners are all air
  EXPECT_EQ(head.value_max(), -1000);
}

TEST(SheppLoganErrors, RejectsSizesOutside2To1024) {
  expect_error([] { make_shepp_logan(1); }, ErrorKind::argument, "shepp-logan size 1: expected 2 to 1024");
  expect_error([] { make_shepp_logan(0); }, ErrorKind::argument, "shepp-logan size 0");
  expect_error([] { make_shepp_logan(1025); }, ErrorKind::argument, "shepp-logan size 1025");
}

TEST(MarschnerLobb, HandComputedValues) {
  // Origin: sin 0 = 0, r = 0 so rho = cos(12 pi) = 1: (1 + .25 * 2) / 2.5 = .6.
  EXPECT_NEAR(marschner_lobb(0, 0, 0), 0.6, 1e-12);
  EXPECT_NEAR(marschner_lobb(0, 0, 1), 0.2, 1e-12);   // (0 + .5) / 2.5
  EXPECT_NEAR(marschner_lobb(0, 0, -1), 1.0, 1e-12);  // (2 + .5) / 2.5, the maximum
  EXPECT_NEAR(marschner_lobb(1, 0, 0), 0.6, 1e-12);   // r = 1: cos(pi/2) = 0, rho = 1
  // cos(pi r / 2) = 1/12 makes rho = cos(pi) = -1: (1 + 0) / 2.5 = .4.
  const double r = 2 / std::numbers::pi * std::acos(1.0 / 12);
  EXPECT_NEAR(marschner_lobb(r * 0.6, r * 0.8, 0), 0.4, 1e-12);
}

TEST(MarschnerLobb, StaysInUnitInterval) {
  for (double x = -1; x <= 1; x += 0.05)
    for (double y = -1; y <= 1; y += 0.05)
      for (double z = -1; z <= 1; z += 0.05) {
        const double v = marschner_lobb(x, y, z);
        ASSERT_GE(v, 0.0);
        ASSERT_LE(v, 1.0);
      }
}

TEST(MarschnerLobb, SampledVolumeMatchesFunctionExactly) {
  const int n = 41;
  const Volume v = make_marschner_lobb(n);
  EXPECT_EQ(v.dims(), (Dims{n, n, n}));
  EXPECT_EQ(v.type(), ScalarType::float32);
  EXPECT_DOUBLE_EQ(v.spacing_mm().x, 2.0 / 40);
  EXPECT_EQ(v.origin_mm().x, -1.0);
  EXPECT_EQ(v.origin_mm().z, -1.0);
  for (std::int64_t k = 0; k < n; ++k)
    for (std::int64_t j = 0; j < n; ++j)
      for (std::int64_t i = 0; i < n; ++i) {
        auto coord = [&](std::int64_t c) { return -1.0 + 2.0 * static_cast<double>(c) / static_cast<double>(n - 1); };
        ASSERT_EQ(v.data<float>()[v.index(i, j, k)], static_cast<float>(marschner_lobb(coord(i), coord(j), coord(k))))
            << i << ", " << j << ", " << k;
      }
  EXPECT_GE(v.value_min(), 0.0);
  EXPECT_LE(v.value_max(), 1.0);
  EXPECT_FLOAT_EQ(v.value_at(20, 20, 20), 0.6f);
}

TEST(MarschnerLobb, RejectsTinySize) {
  expect_error([] { make_marschner_lobb(1); }, ErrorKind::argument, "marschner-lobb size 1");
}

TEST(Sphere, SignAndCentreValue) {
  const Volume s = make_sphere_distance(21, 6);
  EXPECT_EQ(s.type(), ScalarType::float32);
  EXPECT_FLOAT_EQ(s.value_at(10, 10, 10), -6.0f);   // centre (n - 1) / 2 = 10
  EXPECT_FLOAT_EQ(s.value_at(16, 10, 10), 0.0f);    // on the surface
  EXPECT_LT(s.value_at(13, 12, 11), 0.0);           // inside
  EXPECT_GT(s.value_at(0, 0, 0), 0.0);              // corner
  EXPECT_FLOAT_EQ(s.value_at(0, 0, 0), static_cast<float>(std::sqrt(300.0) - 6));
  EXPECT_FLOAT_EQ(s.value_min(), -6.0f);
}

TEST(Sphere, EvenSizeCentreIsBetweenVoxels) {
  const Volume s = make_sphere_distance(4, 1);
  EXPECT_FLOAT_EQ(s.value_at(1, 1, 1), static_cast<float>(std::sqrt(0.75) - 1));
  EXPECT_EQ(s.value_at(1, 1, 1), s.value_at(2, 2, 2));
}

TEST(Ramp, FormulaAtCorners) {
  const Dims d{4, 5, 6};
  const Volume r = make_ramp(d, 2, {0.5, -1, 3});
  EXPECT_EQ(r.dims(), d);
  EXPECT_FLOAT_EQ(r.value_at(0, 0, 0), 2.0f);
  EXPECT_FLOAT_EQ(r.value_at(3, 0, 0), 3.5f);
  EXPECT_FLOAT_EQ(r.value_at(0, 4, 0), -2.0f);
  EXPECT_FLOAT_EQ(r.value_at(0, 0, 5), 17.0f);
  EXPECT_FLOAT_EQ(r.value_at(3, 4, 5), 2 + 1.5f - 4 + 15);
  EXPECT_FLOAT_EQ(r.value_min(), -2.0f);
  EXPECT_FLOAT_EQ(r.value_max(), 18.5f);
}

TEST(Ramp, RejectsNonFiniteGradient) {
  expect_error([] { make_ramp({2, 2, 2}, 0, {0, NAN, 0}); }, ErrorKind::argument, "ramp gradient y");
}

TEST(Box, OneInsideInclusiveZeroOutside) {
  const Volume b = make_box({5, 5, 5}, {1, 2, 3}, {2, 2, 4});
  EXPECT_EQ(b.value_at(1, 2, 3), 1.0);
  EXPECT_EQ(b.value_at(2, 2, 4), 1.0);
  EXPECT_EQ(b.value_at(0, 2, 3), 0.0);
  EXPECT_EQ(b.value_at(3, 2, 3), 0.0);
  EXPECT_EQ(b.value_at(1, 1, 3), 0.0);
  EXPECT_EQ(b.value_at(1, 2, 2), 0.0);
  double sum = 0;
  for (std::int64_t k = 0; k < 5; ++k)
    for (std::int64_t j = 0; j < 5; ++j)
      for (std::int64_t i = 0; i < 5; ++i) sum += b.value_at(i, j, k);
  EXPECT_EQ(sum, 2 * 1 * 2);
}

TEST(Box, ClampedToTheGrid) {
  const Volume b = make_box({3, 3, 3}, {-5, -5, 2}, {10, 10, 10});
  EXPECT_EQ(b.value_at(0, 0, 2), 1.0);
  EXPECT_EQ(b.value_at(2, 2, 2), 1.0);
  EXPECT_EQ(b.value_at(2, 2, 1), 0.0);
}

TEST(Constant, EveryVoxel) {
  const Volume c = make_constant({3, 2, 1}, 0.25);
  EXPECT_EQ(c.value_min(), 0.25);
  EXPECT_EQ(c.value_max(), 0.25);
  EXPECT_EQ(c.spacing_mm().x, 1.0);
}

TEST(MakePhantom, ByNameAndUnknownName) {
  EXPECT_EQ(make_phantom("shepp-logan", 16).type(), ScalarType::int16);
  EXPECT_EQ(make_phantom("marschner-lobb", 9).dims(), (Dims{9, 9, 9}));
  const Volume s = make_phantom("sphere", 20);
  EXPECT_FLOAT_EQ(s.value_min(), static_cast<float>(std::sqrt(0.75) - 7));  // radius .35 * 20 = 7
  expect_error([] { make_phantom("teapot", 8); }, ErrorKind::argument,
               "unknown phantom 'teapot', expected shepp-logan, marschner-lobb or sphere");
}

}  // namespace
}  // namespace dasray
