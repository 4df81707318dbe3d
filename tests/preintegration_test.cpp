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

}  // namespace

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
