// Pre-integrated classification: the segment table against 10 000 sub-steps of the same
// classification, the constant segment against the plain table entry, and the stated bound
// on the self-attenuation approximation of the colour.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>

#include "dasray/preintegration.h"
#include "dasray/transfer_function.h"

using namespace dasray;

namespace {

TransferFunction random_tf(std::mt19937& rng) {
  std::uniform_real_distribution<double> value(0, 1000);
  std::uniform_real_distribution<float> unit(0, 1), opacity(0, 0.95f);
  const int n = 2 + int(rng() % 5);
  std::vector<double> values;
  for (int i = 0; i < n; ++i) values.push_back(value(rng));
  std::sort(values.begin(), values.end());
  std::vector<TfPoint> points;
  for (double v : values) points.push_back({v, {unit(rng), unit(rng), unit(rng), unit(rng) < 0.3f ? 0.0f : opacity(rng)}});
  return TransferFunction(points);
}

struct Fine {
  double alpha = 0, color[3] = {0, 0, 0};
  float c_lo[3] = {1, 1, 1}, c_hi[3] = {0, 0, 0};
};

// The segment sub-stepped: `steps` midpoint samples of the table along the linear value,
// composited front to back.
Fine sub_step(const TfTable& table, float vf, float vb, double length, int steps) {
  Fine out;
  const double dl = length / steps;
  double transmittance = 1;
  for (int i = 0; i < steps; ++i) {
    const float v = float(vf + (vb - vf) * ((i + 0.5) / steps));
    const Rgba& e = table.lookup(v);
    const double a = 1 - std::exp(-double(e.a) * dl);
    const float c[3] = {e.r, e.g, e.b};
    for (int ch = 0; ch < 3; ++ch) {
      out.color[ch] += transmittance * a * c[ch];
      if (e.a > 0) out.c_lo[ch] = std::min(out.c_lo[ch], c[ch]), out.c_hi[ch] = std::max(out.c_hi[ch], c[ch]);
    }
    transmittance *= 1 - a;
  }
  out.alpha = 1 - transmittance;
  return out;
}

// The segment in double from the exact prefix integral (the arithmetic before the float
// table): what the float pair table is checked against.
SegmentClass double_segment(const TfTable& table, float vf, float vb) {
  const std::uint32_t jf = table.index(vf), jb = table.index(vb);
  if (jf == jb) return table.entries[jf];
  const auto integrals = [&](double x, double out[4]) {
    const std::size_t n = table.entries.size();
    const double u = x + 0.5;
    const std::size_t j = u < 0 ? 0 : (u >= double(n) ? n - 1 : std::size_t(u));
    double p[4] = {0, 0, 0, 0};
    for (std::size_t i = 0; i < j; ++i) {
      const Rgba& e = table.entries[i];
      p[0] += double(e.a * e.r), p[1] += double(e.a * e.g), p[2] += double(e.a * e.b), p[3] += double(e.a);
    }
    const Rgba& e = table.entries[j];
    const double rest = u - double(j);
    out[0] = p[0] + double(e.a * e.r) * rest, out[1] = p[1] + double(e.a * e.g) * rest;
    out[2] = p[2] + double(e.a * e.b) * rest, out[3] = p[3] + double(e.a) * rest;
  };
  const double xf = double((vf - table.value_lo) * table.scale), xb = double((vb - table.value_lo) * table.scale);
  double a[4], b[4];
  integrals(xf, a);
  integrals(xb, b);
  const double ds = b[3] - a[3];
  SegmentClass c;
  c.a = float(ds / (xb - xf));
  if (!(c.a > 0.0f)) return {0, 0, 0, 0};
  c.r = float((b[0] - a[0]) / ds), c.g = float((b[1] - a[1]) / ds), c.b = float((b[2] - a[2]) / ds);
  return c;
}

}  // namespace

// The float pair table gives the double integral's segment to a few float ulps: its mean
// extinction within 1e-5 relative (to it or the larger end entry's sigma, for near-empty chords),
// its colour within 1e-5.
TEST(Preintegration, FloatTableMatchesTheDoubleIntegral) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<float> value(-50, 1050), unit(0, 1);
  double worst_a = 0, worst_c = 0;
  for (int trial = 0; trial < 100; ++trial) {
    const TfTable table = TfTable::build(random_tf(rng), 0, 1000);
    const PreintegrationTable pre(table);
    float sigma_max = 0;
    for (const Rgba& e : table.entries) sigma_max = std::max(sigma_max, e.a);
    for (int i = 0; i < 200; ++i) {
      const float vf = value(rng);
      // Long chords and chords across one entry edge (the cancellation-prone case).
      const float vb = unit(rng) < 0.5f ? value(rng) : vf + (unit(rng) - 0.5f) * 0.6f;
      const SegmentClass f = pre.segment(vf, vb), d = double_segment(table, vf, vb);
      const double scale = std::max({double(d.a), double(table.lookup(vf).a), double(table.lookup(vb).a), 1e-3 * sigma_max, 1e-30});
      const double ea = std::fabs(double(f.a) - double(d.a)) / scale;
      ASSERT_LE(ea, 1e-5) << vf << " -> " << vb << ": " << f.a << " vs " << d.a;
      worst_a = std::max(worst_a, ea);
      if (d.a > 1e-3f * sigma_max) {
        const double ec = std::max({std::fabs(f.r - d.r), std::fabs(f.g - d.g), std::fabs(f.b - d.b)});
        ASSERT_LE(ec, 1e-5) << vf << " -> " << vb;
        worst_c = std::max(worst_c, ec);
      }
    }
  }
  std::printf("float table vs double: worst mean-sigma difference %.2e (relative), colour %.2e\n", worst_a, worst_c);
}

TEST(Preintegration, LinearSegmentMatchesTenThousandSubSteps) {
  std::mt19937 rng(13);
  std::uniform_real_distribution<float> value(-50, 1050);
  std::uniform_real_distribution<double> length(0.01, 4.0);
  double worst_alpha = 0, worst_color_excess = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const TransferFunction tf = random_tf(rng);
    const TfTable table = TfTable::build(tf, 0, 1000);
    const PreintegrationTable pre(table);
    const float vf = value(rng), vb = value(rng);
    const double l = length(rng);
    const SegmentClass c = pre.segment(vf, vb);
    const double tau = double(c.a) * l, alpha = 1 - std::exp(-tau);
    const Fine fine = sub_step(table, vf, vb, l, 10000);
    EXPECT_NEAR(alpha, fine.alpha, 1e-4) << "trial " << trial << ": " << vf << " -> " << vb << " over " << l;
    worst_alpha = std::max(worst_alpha, std::fabs(alpha - fine.alpha));
    // The colour: exact opacity times the extinction-weighted mean colour, off by at most
    // (colour range) / 2 * W(tau) for self-attenuation.
    const float mean[3] = {c.r, c.g, c.b};
    for (int ch = 0; ch < 3; ++ch) {
      if (!(fine.c_hi[ch] >= fine.c_lo[ch])) continue;
      const double bound = 0.5 * (fine.c_hi[ch] - fine.c_lo[ch]) * segment_colour_error_weight(tau) + 1e-4;
      const double err = std::fabs(alpha * mean[ch] - fine.color[ch]);
      EXPECT_LE(err, bound) << "trial " << trial << " channel " << ch;
      worst_color_excess = std::max(worst_color_excess, err - bound);
    }
  }
  std::printf("worst opacity error %.2e, worst colour error minus bound %.2e\n", worst_alpha, worst_color_excess);
}

TEST(Preintegration, ConstantSegmentIsThePlainClassificationExactly) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> value(-100, 1100);
  for (int trial = 0; trial < 200; ++trial) {
    const TfTable table = TfTable::build(random_tf(rng), 0, 1000);
    const PreintegrationTable pre(table);
    const float v = value(rng);
    const SegmentClass c = pre.segment(v, v);
    const Rgba& e = table.lookup(v);
    EXPECT_EQ(std::memcmp(&c, &e, sizeof c), 0) << v;
    // Hence the opacity the marches compute from it is the non-pre-integrated one, bit for bit.
    const float l = 0.37f;
    EXPECT_EQ(1.0f - std::exp(-c.a * l), 1.0f - std::exp(-e.a * l));
  }
}

TEST(Preintegration, SelfAttenuationWeightIsQuarterTauSquaredForThinSegments) {
  for (double tau : {1e-3, 1e-2, 0.05}) EXPECT_NEAR(segment_colour_error_weight(tau), tau * tau / 4, tau * tau * tau / 4);
  // Thick segments: |w| integrates to at most 2 (1 - exp(-tau)).
  EXPECT_LT(segment_colour_error_weight(50.0), 2.0);
  EXPECT_GT(segment_colour_error_weight(2.0), segment_colour_error_weight(1.0));
}
