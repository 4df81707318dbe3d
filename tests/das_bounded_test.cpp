// The bounded DAS rule: the block bound holds, no step the rule certifies holds an isovalue
// crossing that a fine fixed-step search finds, the error estimate of each piece holds
// against the piece sub-stepped finely, and --das-rule paper is today's image.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "dasray/das_bounds.h"
#include "dasray/prepared_volume.h"
#include "dasray/io.h"
#include "dasray/phantom.h"
#include "dasray/preintegration.h"
#include "dasray/render.h"
#include "dasray/sampling.h"
#include "render/das_bounded_rule.h"
#include "test_support.h"

using namespace dasray;

namespace {

// A volume, a transfer function and an isovalue to walk rays through.
struct Scene {
  Volume volume;
  TransferFunction tf;
  float isovalue;
};

Scene phantom_scene() {
  Volume v = make_shepp_logan(64);
  TransferFunction tf({{0.15, {0.5f, 0.5f, 0.5f, 0.0f}}, {0.3, {0.9f, 0.8f, 0.7f, 0.2f}}, {1.0, {1, 1, 1, 0.6f}}});
  return {std::move(v), tf, 0.15f};
}

// Value at index position p, through the same trilinear reconstruction the renderer uses.
float value_at(const Volume& v, Vec3f p) {
  return visit_scalar(v.type(), [&](auto tag) {
    using T = decltype(tag);
    return sample_trilinear(GridView<T>(v), p);
  });
}

Vec3f random_direction(std::mt19937& rng) {
  std::normal_distribution<float> n(0, 1);
  Vec3f d{n(rng), n(rng), n(rng)};
  const float l = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
  return {d.x / l, d.y / l, d.z / l};
}

Vec3f random_point(std::mt19937& rng, const Volume& v) {
  const Dims d = v.dims();
  std::uniform_real_distribution<float> x(0, float(d.x - 1)), y(0, float(d.y - 1)), z(0, float(d.z - 1));
  return {x(rng), y(rng), z(rng)};
}

Vec3f along(Vec3f p, Vec3f u, float s) { return {p.x + u.x * s, p.y + u.y * s, p.z + u.z * s}; }

void check_bound_holds(const Scene& s) {
  const DasBoundGrid bounds(s.volume);
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> reach(0, DasBoundGrid::kReach);
  int tight = 0;
  for (int i = 0; i < 20000; ++i) {
    const Vec3f p = random_point(rng, s.volume), u = random_direction(rng);
    const float h = reach(rng);
    const float change = std::fabs(value_at(s.volume, along(p, u, h)) - value_at(s.volume, p));
    ChangeBound walk(bounds, p, BoundRay(u));
    walk.reach_of(INFINITY, h);
    const float bound = walk.change_within(h);
    ASSERT_LE(change, bound * 1.0001f + 1e-4f) << "at " << p.x << "," << p.y << "," << p.z << " h " << h;
    tight += change > 0.5f * bound;
  }
  EXPECT_GT(tight, 0) << "the bound is never within 2x of the change: too loose to be useful";
}

// The bound carried along a ray (advance() from step to step, as the marches use it, with
// the odd jump past the walk as empty-space skipping makes) holds like a fresh one.
void check_carried_bound_holds(const Scene& s) {
  const DasBoundGrid bounds(s.volume);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> unit(0, 1);
  int checked = 0;
  for (int r = 0; r < 500; ++r) {
    const Vec3f p = random_point(rng, s.volume), u = random_direction(rng);
    ChangeBound walk(bounds, BoundRay(u));
    for (float t = 0; t < 60.0f; t += unit(rng) < 0.1f ? 12.0f * unit(rng) : 0.5f + 2.0f * unit(rng)) {
      walk.advance(along(p, u, t), t);
      const float h = DasBoundGrid::kReach * unit(rng);
      walk.reach_of(INFINITY, h);
      const float bound = walk.change_within(h);
      const float change = std::fabs(value_at(s.volume, along(p, u, t + h)) - value_at(s.volume, along(p, u, t)));
      ASSERT_LE(change, bound * 1.0001f + 1e-4f) << "ray " << r << " at t " << t << " h " << h;
      ++checked;
    }
  }
  EXPECT_GT(checked, 5000);
}

// Walks random rays with the bounded rule (values and bounds as the march reads them) and
// compares its steps with a fine fixed-step crossing search (0.01 voxel).
void check_no_crossing_skipped(const Scene& s, bool composite, float d2) {
  const DasBoundGrid bounds(s.volume);
  const TfTable table = TfTable::build(s.tf, s.volume.value_min(), s.volume.value_max());
  const SigmaRange sigma(table);
  std::mt19937 rng(2);
  const float T = s.isovalue, d1 = 0.25f;
  int crossings = 0, certified_misses = 0, thin_pairs = 0;
  for (int r = 0; r < 400; ++r) {
    const Vec3f p = random_point(rng, s.volume), u = random_direction(rng);
    const float length = 40;
    float t = 0, v = value_at(s.volume, p);
    ChangeBound walk(bounds, BoundRay(u));  // one walk a ray, as the marches carry it
    while (t < length) {
      walk.advance(along(p, u, t), t);
      const BoundedStepInput in{v, T, &walk, 1.0f, d1, d2, 0.02f, composite};
      const float h = bounded_das_step(in, sigma);
      const float tn = std::min(t + h, length);
      const float vn = value_at(s.volume, along(p, u, tn));
      // The fine search inside [t, tn].
      int inside = 0;
      float prev = v;
      for (float q = t + 0.01f; q < tn; q += 0.01f) {
        const float w = value_at(s.volume, along(p, u, q));
        inside += (w < T) != (prev < T);
        prev = w;
      }
      inside += (vn < T) != (prev < T);
      crossings += inside;
      const bool seen = (v < T) != (vn < T);
      if (inside > 0 && !seen) {
        // Only a step clamped to D1 may hold crossings the ends do not show: a feature thinner than D1.
        if (h > d1 * 1.0001f) ++certified_misses;
        else ++thin_pairs;
      }
      t = tn;
      v = vn;
    }
  }
  std::printf("D2 %.0f: crossings %d, missed in certified steps %d, pairs thinner than D1 %d\n", d2, crossings,
              certified_misses, thin_pairs);
  EXPECT_GT(crossings, 100) << "the rays should meet the isosurface";
  EXPECT_EQ(certified_misses, 0);
  EXPECT_LE(thin_pairs, crossings / 50) << "more than 2% of the crossings sat in pairs thinner than D1";
}

// Each step's piece: its opacity and premultiplied colour (pre-integrated, and classified by
// its start value) against the same piece sub-stepped 2000 times, where the rule says the
// error is within tolerance: opacity within h (sigma_max - sigma_min), colour within that
// plus h sigma_max. The tolerances are loose so that visible pieces longer than D1 pass too.
void check_error_estimate(const Scene& s, float tol) {
  const DasBoundGrid bounds(s.volume);
  const TfTable table = TfTable::build(s.tf, s.volume.value_min(), s.volume.value_max());
  const SigmaRange sigma(table);
  const PreintegrationTable pre(table);
  std::mt19937 rng(3);
  const float d1 = 0.25f, d2 = 2.0f;
  int checked = 0, long_steps = 0, visible = 0;
  double worst = 0, worst_colour = 0;
  for (int i = 0; i < 5000; ++i) {
    const Vec3f p = random_point(rng, s.volume), u = random_direction(rng);
    const float v = value_at(s.volume, p);
    ChangeBound walk(bounds, p, BoundRay(u));
    const float h = bounded_das_step({v, s.isovalue, &walk, 1.0f, d1, d2, tol, true}, sigma);
    const float reach = walk.change_within(h);
    float lo, hi;
    sigma.extremes(v - reach, v + reach, &lo, &hi);
    const float estimate = h * (hi - lo), colour_estimate = estimate + h * hi;
    if (colour_estimate > tol) continue;  // clamped at D1 with a larger error: the rule promises nothing
    const float vn = value_at(s.volume, along(p, u, h));
    // The fine piece: opacity and premultiplied red, front to back.
    double tau = 0, red = 0;
    const int n = 2000;
    for (int k = 0; k < n; ++k) {
      const Rgba c = table.lookup(value_at(s.volume, along(p, u, h * (k + 0.5f) / n)));
      const double a = 1 - std::exp(-double(c.a) * h / n);
      red += std::exp(-tau) * a * c.r;
      tau += c.a * h / n;
    }
    const double fine = 1 - std::exp(-tau);
    const SegmentClass ps = pre.segment(v, vn), ss = table.lookup(v);
    const double preint = 1 - std::exp(-double(ps.a) * h), start = 1 - std::exp(-double(ss.a) * h);
    const double err = std::max(std::fabs(preint - fine), std::fabs(start - fine));
    const double colour_err = std::max(std::fabs(preint * ps.r - red), std::fabs(start * ss.r - red));
    EXPECT_LE(err, estimate + 1e-3) << "piece of " << h << " voxels from value " << v;
    EXPECT_LE(colour_err, colour_estimate + 1e-3) << "piece of " << h << " voxels from value " << v;
    worst = std::max(worst, err);
    worst_colour = std::max(worst_colour, colour_err);
    ++checked;
    long_steps += h > 1.0f;
    visible += fine > 1e-3;
  }
  std::printf("checked %d pieces (%d longer than 1 voxel, %d visible), worst opacity error %.4f, colour %.4f "
              "(tolerance %.2f)\n", checked, long_steps, visible, worst, worst_colour, tol);
  EXPECT_GT(checked, 1000);
  EXPECT_GT(long_steps, 100);
  EXPECT_GT(visible, 50);
}

// bounded_das_step (with its D1 shortcut) takes exactly walked_das_step's step on random
// states (values, transmittances, tolerances), and the shortcut fires often.
void check_shortcut_exact(const Scene& s) {
  const DasBoundGrid bounds(s.volume);
  const TfTable table = TfTable::build(s.tf, s.volume.value_min(), s.volume.value_max());
  const SigmaRange sigma(table);
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> unit(0, 1);
  int at_d1 = 0, walked = 0;
  for (int i = 0; i < 20000; ++i) {
    const Vec3f p = random_point(rng, s.volume), u = random_direction(rng);
    const float v = value_at(s.volume, p);
    const float transmittance = unit(rng) < 0.3f ? 1.0f : unit(rng);
    const float tol = unit(rng) < 0.5f ? 0.001f : 0.05f * unit(rng) + 1e-4f;
    const float d1 = 0.5f, d2 = unit(rng) < 0.5f ? 2.0f : 4.0f;
    const bool composite = unit(rng) < 0.8f;
    ChangeBound fast_bound(bounds, p, BoundRay(u)), walk_bound(bounds, p, BoundRay(u));
    const float fast = bounded_das_step({v, s.isovalue, &fast_bound, transmittance, d1, d2, tol, composite}, sigma);
    const float slow = walked_das_step({v, s.isovalue, &walk_bound, transmittance, d1, d2, tol, composite}, sigma);
    ASSERT_EQ(fast, slow) << "value " << v << " transmittance " << transmittance << " tolerance " << tol;
    if (composite && transmittance * d1 * sigma.at(v) >= tol) ++at_d1;
    else ++walked;
  }
  std::printf("shortcut to D1 %d, walked %d\n", at_d1, walked);
  EXPECT_GT(at_d1, 500);
  EXPECT_GT(walked, 500);
}

Scene cranium_scene(const std::filesystem::path& dir) {
  Volume v = read_volume(dir / "ct_head_invesalius_0051" / "ct0051.nhdr");
  TransferFunction tf = make_preset("ct-bone", v);
  const float T = float(tf.first_opaque_value());
  return {std::move(v), tf, T};
}

}  // namespace

TEST(DasBounds, BoundHoldsOnThePhantom) { check_bound_holds(phantom_scene()); }

TEST(DasBounds, CarriedBoundHoldsOnThePhantom) { check_carried_bound_holds(phantom_scene()); }

TEST(DasBounds, BoundHoldsOnARealScan) {
  DASRAY_REQUIRE_SHARED_DATA(dir);
  check_bound_holds(cranium_scene(dir));
}

TEST(DasBounds, CarriedBoundHoldsOnARealScan) {
  DASRAY_REQUIRE_SHARED_DATA(dir);
  check_carried_bound_holds(cranium_scene(dir));
}

TEST(DasBoundedRule, ShortcutTakesTheWalkedStepOnThePhantom) { check_shortcut_exact(phantom_scene()); }

TEST(DasBoundedRule, ShortcutTakesTheWalkedStepOnARealScan) {
  DASRAY_REQUIRE_SHARED_DATA(dir);
  check_shortcut_exact(cranium_scene(dir));
}

TEST(DasBoundedRule, NeverStepsOverACrossingOnThePhantom) {
  for (float d2 : {2.0f, 4.0f}) {
    check_no_crossing_skipped(phantom_scene(), true, d2);
    check_no_crossing_skipped(phantom_scene(), false, d2);
  }
}

TEST(DasBoundedRule, NeverStepsOverACrossingOnARealScan) {
  DASRAY_REQUIRE_SHARED_DATA(dir);
  check_no_crossing_skipped(cranium_scene(dir), true, 2.0f);
  check_no_crossing_skipped(cranium_scene(dir), true, 4.0f);
}

TEST(DasBoundedRule, ErrorEstimateHoldsOnThePhantom) { check_error_estimate(phantom_scene(), 0.5f); }

TEST(DasBoundedRule, ErrorEstimateHoldsOnARealScan) {
  DASRAY_REQUIRE_SHARED_DATA(dir);
  check_error_estimate(cranium_scene(dir), 0.2f);
}

TEST(DasBoundedRule, PaperRuleIsTodaysImageAndBoundedIsNot) {
  const Volume v = make_shepp_logan(64);
  const TransferFunction tf = phantom_scene().tf;
  RenderParams p;
  p.mode = RenderMode::das;
  p.width = p.height = 48;
  const RenderResult today = render(v, tf, p);
  RenderParams paper = p;
  paper.das.rule = DasRule::paper;
  paper.das.tolerance = 0.5f;  // the paper's rule does not read it
  const RenderResult same = render(v, tf, paper);
  ASSERT_EQ(today.image.pixels.size(), same.image.pixels.size());
  EXPECT_EQ(std::memcmp(today.image.pixels.data(), same.image.pixels.data(), today.image.pixels.size() * sizeof(float)), 0);
  EXPECT_EQ(today.stats.samples, same.stats.samples);
  RenderParams bounded = p;
  bounded.das.rule = DasRule::bounded;
  const RenderResult other = render(v, tf, bounded);
  EXPECT_NE(std::memcmp(today.image.pixels.data(), other.image.pixels.data(), today.image.pixels.size() * sizeof(float)), 0);
  EXPECT_GT(other.stats.samples, 0);
}

TEST(DasBoundedRule, RejectsABadTolerance) {
  RenderParams p;
  p.mode = RenderMode::das;
  p.das.rule = DasRule::bounded;
  p.das.tolerance = 0;
  EXPECT_THROW(render(make_shepp_logan(16), phantom_scene().tf, p), Error);
  EXPECT_THROW(parse_das_rule("sometimes"), Error);
}

TEST(DasBoundedRule, APreparedVolumeKeepsItsBoundGridAndGivesTheSameImage) {
  const Volume v = make_shepp_logan(48);
  const TransferFunction tf = phantom_scene().tf;
  RenderParams p;
  p.mode = RenderMode::das;
  p.das.rule = DasRule::bounded;
  p.width = p.height = 40;
  const PreparedVolume prepared = PreparedVolume::borrow(v);
  const RenderResult built = render(v, tf, p);
  const RenderResult first = render(prepared, tf, p), kept = render(prepared, tf, p);
  EXPECT_EQ(built.image.pixels, first.image.pixels);
  EXPECT_EQ(built.image.pixels, kept.image.pixels);
  EXPECT_EQ(built.stats.samples, kept.stats.samples);
  EXPECT_EQ(prepared.times_built(PreparedPart::das_bounds), 1);
}
