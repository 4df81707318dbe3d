// PreparedVolume (include/dasray/prepared_volume.h): a render through it equals render(volume)
// bit for bit in every mode, its parts are built once however many renders (and threads) ask,
// and it refuses what it cannot render with a one-line message.
#include <gtest/gtest.h>

#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "dasray/error.h"
#include "dasray/phantom.h"
#include "dasray/prepared_volume.h"
#include "dasray/render.h"
#include "dasray/transfer_function.h"

using namespace dasray;

namespace {

struct Case {
  std::string name;
  RenderParams params;
};

RenderParams small_view() {
  RenderParams p;
  p.width = p.height = 40;
  p.camera.azimuth_deg = 25;
  p.camera.elevation_deg = 15;
  return p;
}

// Every mode, the DAS step rules, the cubic filter and the exact gradient table: the parts a
// prepared volume builds and the paths that read them.
std::vector<Case> every_mode() {
  std::vector<Case> cases;
  const auto add = [&](const std::string& name, auto change) {
    RenderParams p = small_view();
    change(p);
    cases.push_back({name, p});
  };
  add("fixed", [](RenderParams&) {});
  add("fixed exact gradients", [](RenderParams& p) { p.exact_gradients = true; });
  add("fixed no skipping", [](RenderParams& p) { p.empty_space_skipping = false; });
  add("mip", [](RenderParams& p) { p.mode = RenderMode::mip; });
  add("minip", [](RenderParams& p) { p.mode = RenderMode::minip; });
  add("aip", [](RenderParams& p) { p.mode = RenderMode::aip; });
  add("additive", [](RenderParams& p) { p.mode = RenderMode::additive; });
  add("iso", [](RenderParams& p) { p.mode = RenderMode::iso; });
  add("das", [](RenderParams& p) { p.mode = RenderMode::das; });
  add("das exact gradients", [](RenderParams& p) { p.mode = RenderMode::das, p.exact_gradients = true; });
  add("das-iso", [](RenderParams& p) { p.mode = RenderMode::das_iso; });
  add("bounded das", [](RenderParams& p) { p.mode = RenderMode::das, p.das.rule = DasRule::bounded; });
  add("bounded das-iso", [](RenderParams& p) { p.mode = RenderMode::das_iso, p.das.rule = DasRule::bounded; });
  add("cubic fixed", [](RenderParams& p) { p.filter = Filter::cubic; });
  add("cubic das", [](RenderParams& p) { p.filter = Filter::cubic, p.mode = RenderMode::das; });
  add("cubic iso", [](RenderParams& p) { p.filter = Filter::cubic, p.mode = RenderMode::iso; });
  add("enhanced das", [](RenderParams& p) { p.mode = RenderMode::das, p.enhance = true; });
  return cases;
}

void expect_same(const RenderResult& a, const RenderResult& b, const std::string& what) {
  EXPECT_EQ(a.image.pixels, b.image.pixels) << what;
  EXPECT_EQ(a.depth_mm, b.depth_mm) << what;
  EXPECT_EQ(a.stats.samples, b.stats.samples) << what;
  EXPECT_EQ(a.stats.bisection_iterations, b.stats.bisection_iterations) << what;
}

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

// The int16 CT phantom takes the packet core where it can; the float phantom the per-ray path.
TEST(PreparedVolume, RendersEveryModeBitForBitAsRenderOfTheVolume) {
  for (const Volume& v : {make_phantom("shepp-logan", 40), make_phantom("marschner-lobb", 40)}) {
    const TransferFunction tf = v.type() == ScalarType::int16
                                    ? make_preset("ct-bone", v)
                                    : TransferFunction({{0.15, {0.5f, 0.5f, 0.5f, 0.0f}}, {0.3, {0.9f, 0.8f, 0.7f, 0.2f}},
                                                        {1.0, {1, 1, 1, 0.6f}}});
    const PreparedVolume prepared = PreparedVolume::borrow(v);
    for (const Case& c : every_mode()) {
      const std::string what = c.name + (v.type() == ScalarType::int16 ? " (int16)" : " (float)");
      const RenderResult fresh = render(v, tf, c.params);
      expect_same(fresh, render(prepared, tf, c.params), what + ", first render through the prepared volume");
      expect_same(fresh, render(prepared, tf, c.params), what + ", with its parts kept");
    }
    // render(volume) prepares too, so the parts must also be the ones the parameters name.
    RenderParams compact = small_view(), exact = compact, cubic = compact;
    exact.exact_gradients = true;
    cubic.filter = Filter::cubic;
    EXPECT_NE(render(prepared, tf, compact).image.pixels, render(prepared, tf, exact).image.pixels);
    EXPECT_NE(render(prepared, tf, compact).image.pixels, render(prepared, tf, cubic).image.pixels);
  }
}

constexpr PreparedPart kEveryPart[] = {PreparedPart::compact_gradients,    PreparedPart::exact_gradients,
                                       PreparedPart::macrocells,           PreparedPart::das_bounds,
                                       PreparedPart::bspline_coefficients, PreparedPart::bspline_macrocells,
                                       PreparedPart::octant_ranges};

TEST(PreparedVolume, BuildsEachPartOnceAcrossRepeatedRenders) {
  const Volume v = make_phantom("shepp-logan", 24);
  const TransferFunction tf = make_preset("ct-bone", v);
  const PreparedVolume prepared = PreparedVolume::borrow(v);
  for (int round = 0; round < 3; ++round)
    for (const Case& c : every_mode()) render(prepared, tf, c.params);
  for (PreparedPart part : kEveryPart) EXPECT_EQ(prepared.times_built(part), 1) << "part " << int(part);
}

TEST(PreparedVolume, BuildsEachPartOnceAcrossConcurrentRenders) {
  const Volume v = make_phantom("shepp-logan", 32);
  const TransferFunction tf = make_preset("ct-bone", v);
  const PreparedVolume prepared(v);
  for (PreparedPart part : kEveryPart) EXPECT_EQ(prepared.times_built(part), 0) << "nothing is built before a render asks";
  std::vector<Case> cases = every_mode();
  std::vector<std::thread> threads;
  for (int t = 0; t < 6; ++t)
    threads.emplace_back([&, t] {
      const PreparedVolume copy = prepared;  // copies share the parts
      for (std::size_t i = 0; i < cases.size(); ++i) {
        RenderParams p = cases[(i + std::size_t(t)) % cases.size()].params;
        p.threads = 1;
        render(copy, tf, p);
      }
    });
  for (std::thread& t : threads) t.join();
  for (PreparedPart part : kEveryPart) EXPECT_EQ(prepared.times_built(part), 1) << "part " << int(part);
}

TEST(PreparedVolume, BuildsOnlyWhatARenderNeeds) {
  const Volume v = make_phantom("shepp-logan", 24);
  const PreparedVolume prepared = PreparedVolume::borrow(v);
  RenderParams p = small_view();
  p.mode = RenderMode::mip;
  render(prepared, make_preset("ct-bone", v), p);
  EXPECT_EQ(prepared.times_built(PreparedPart::compact_gradients), 0) << "MIP neither shades nor skips";
  EXPECT_EQ(prepared.times_built(PreparedPart::macrocells), 0);
  EXPECT_EQ(prepared.times_built(PreparedPart::octant_ranges), 0);
  p.mode = RenderMode::fixed;
  render(prepared, make_preset("ct-bone", v), p);
  EXPECT_EQ(prepared.times_built(PreparedPart::compact_gradients), 1);
  EXPECT_EQ(prepared.times_built(PreparedPart::macrocells), 1);
  EXPECT_EQ(prepared.times_built(PreparedPart::das_bounds), 0);
  EXPECT_EQ(prepared.times_built(PreparedPart::bspline_coefficients), 0);
  EXPECT_EQ(prepared.times_built(PreparedPart::octant_ranges), 1) << "fixed walks octants";
  p.mode = RenderMode::iso;
  render(prepared, make_preset("ct-bone", v), p);
  EXPECT_EQ(prepared.times_built(PreparedPart::octant_ranges), 1) << "iso walks the same octants";
}

TEST(PreparedVolume, ShadesFromATableGivenToIt) {
  const Volume v = make_phantom("shepp-logan", 32);
  const TransferFunction tf = make_preset("ct-bone", v);
  const PreparedVolume prepared = PreparedVolume::borrow(v);
  const RenderParams p = small_view();
  const auto exact = std::make_shared<const GradientTable>(v, GradientFormat::exact);
  RenderParams exact_params = p;
  exact_params.exact_gradients = true;
  // A given table keeps its own format: the exact one, asked for or not.
  EXPECT_EQ(render(prepared.with_gradients(exact), tf, p).image.pixels, render(v, tf, exact_params).image.pixels);
  EXPECT_EQ(prepared.times_built(PreparedPart::compact_gradients), 0);
  EXPECT_EQ(render(prepared.with_gradients(nullptr), tf, p).image.pixels, render(v, tf, p).image.pixels);
}

TEST(PreparedVolume, RefusesWhatItCannotRenderWithOneLine) {
  const std::string empty = message_of([] { (void)PreparedVolume(Volume{}); });
  EXPECT_EQ(empty, "cannot render an empty volume");
  Volume sheared = make_constant({8, 8, 8}, 1.0);
  Mat3 skew;
  skew.m[0][1] = 0.5;
  sheared.set_direction(skew);
  const std::string shear = message_of([&] { PreparedVolume::borrow(sheared); });
  EXPECT_NE(shear.find("sheared grids are unsupported"), std::string::npos) << shear;
  const Volume a = make_constant({16, 16, 16}, 0.0), b = make_constant({16, 16, 24}, 0.0);
  const auto other = std::make_shared<const GradientTable>(b);
  const std::string dims = message_of([&] { PreparedVolume::borrow(a).with_gradients(other); });
  EXPECT_EQ(dims, "gradient table: built for a 16x16x24 volume, not this 16x16x16 one");
  for (const std::string& m : {empty, shear, dims}) EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  // render(volume) refuses the same way.
  EXPECT_EQ(message_of([] { render(Volume{}, TransferFunction({{0, {1, 1, 1, 1}}, {1, {1, 1, 1, 1}}}), small_view()); }),
            "cannot render an empty volume");
}
