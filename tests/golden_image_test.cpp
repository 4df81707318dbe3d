// The golden-image suite: small renders of every mode on the phantom and on four real scans,
// compared with PNGs frozen under tests/golden/ before the render core changed. A new core
// must stay within PSNR >= 45 dB and SSIM >= 0.99 of them (the project's metrics, on the
// luminance of the 8-bit images), and match bit for bit where the case says the path is exact.
// The PNGs hold the exact int16 x 3 gradient table's pictures; the modes that read the table
// render with the compact codes by default (within the floors) and bit for bit with the exact one.
//
// The PNGs are written only by tests/golden/regenerate.sh, which runs this binary with
// DASRAY_GOLDEN_WRITE set; a test run never rewrites them. Real-scan cases skip with a
// message when ../shared/data is absent.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "dasray/image.h"
#include "dasray/io.h"
#include "dasray/metrics.h"
#include "dasray/phantom.h"
#include "dasray/render.h"
#include "test_support.h"

namespace dasray {
namespace {

constexpr int kSize = 192;
constexpr double kMinPsnrDb = 45.0, kMinSsim = 0.99;

struct Scan {
  std::string name;    // file stem under tests/golden/
  std::string file;    // under ../shared/data; empty: the phantom
  std::string preset;  // transfer function
};

struct Mode {
  std::string name;
  std::function<void(RenderParams*)> set;
  // The render is expected to match its PNG bit for bit (the scalar path, and the packet
  // core where it repeats the scalar arithmetic); otherwise only the PSNR/SSIM floors hold.
  bool exact = true;
  // The mode shades or steps from the gradient table. The PNGs were frozen with the exact
  // int16 x 3 table; the default compact codes (gradient_code.h) move these pictures within
  // the floors, and with RenderParams::exact_gradients they must still match bit for bit.
  bool uses_gradient_table = false;
  // DAS: the table's gradients also predict the steps, so another table changes which thin
  // crossings a step sequence finds (hit or miss, isolated pixels), not only the shading.
  // Where the floors fail for such a case, the quality rule decides instead: against
  // a fine fixed-step reference, no worse than the frozen table's picture by more than 0.3 dB.
  bool steps_from_table = false;
};

const std::vector<Scan>& scans() {
  static const std::vector<Scan> s = {
      {"phantom", "", "ct-bone"},
      {"head_ct", "ct_head_invesalius_0051/ct0051.nhdr", "ct-bone"},
      {"chest_ct", "ct_chest_lidc2/LIDC2.mha", "gray"},
      {"tooth", "ct_tooth/tooth.nrrd", "gray"},
      {"mri", "mri_head_colin27_ch2/ch2.nii.gz", "gray"},
  };
  return s;
}

// Every mode and the options whose paths differ; each sets everything it depends on, so a
// change of a default elsewhere does not move the pictures.
const std::vector<Mode>& modes() {
  static const std::vector<Mode> m = {
      {"fixed", [](RenderParams*) {}, false, true},
      {"fixed_noshade", [](RenderParams* p) { p->shading.enabled = false; }},
      {"fixed_onthefly", [](RenderParams* p) { p->shade_from_table = false; }},
      {"fixed_crop_clip",
       [](RenderParams* p) {
         p->crop = CropBox{4, 200, 10, 180, 2, 90};
         p->clip = ClipPlane{{0.3, 1, 0.2}, 5};
       },
       false, true},
      {"fixed_distance", [](RenderParams* p) { p->distance.fn = DistanceFunction::f1; }, false, true},
      {"mip", [](RenderParams* p) { p->mode = RenderMode::mip; }},
      {"iso", [](RenderParams* p) { p->mode = RenderMode::iso; }, false, true},
      {"das", [](RenderParams* p) { p->mode = RenderMode::das; }, false, true, true},
      {"das_noskip",
       [](RenderParams* p) {
         p->mode = RenderMode::das;
         p->empty_space_skipping = false;
       },
       false, true, true},
      {"das_iso", [](RenderParams* p) { p->mode = RenderMode::das_iso; }, false, true, true},
  };
  return m;
}

RenderParams base_params() {
  RenderParams p;
  p.width = p.height = kSize;
  p.filter = Filter::trilinear;
  p.camera.azimuth_deg = 30;
  p.camera.elevation_deg = 15;
  p.step_voxels = 0.5;
  p.jitter = true;
  p.early_termination = true;
  p.empty_space_skipping = true;
  p.shade_from_table = true;
  p.threads = 2;
  return p;
}

std::filesystem::path golden_dir() { return std::filesystem::path(DASRAY_SOURCE_DIR) / "tests" / "golden"; }

const Volume& volume_of(const Scan& scan) {
  static std::map<std::string, Volume> cache;
  auto it = cache.find(scan.name);
  if (it != cache.end()) return it->second;
  Volume v = scan.file.empty() ? make_shepp_logan(96) : read_volume(test::shared_data_dir() / scan.file);
  return cache.emplace(scan.name, std::move(v)).first->second;
}

Image8 render_case(const Scan& scan, const Mode& mode, bool exact_gradients = false) {
  const Volume& v = volume_of(scan);
  RenderParams p = base_params();
  mode.set(&p);
  p.exact_gradients = exact_gradients;
  if (p.crop) {  // keep the crop inside small volumes
    const Dims d = v.dims();
    CropBox& c = *p.crop;
    c.x1 = std::min(c.x1, double(d.x - 1) * 0.8);
    c.y1 = std::min(c.y1, double(d.y - 1) * 0.8);
    c.z1 = std::min(c.z1, double(d.z - 1) * 0.9);
    p.clip->d = dot(p.clip->normal, {v.origin_mm().x, v.origin_mm().y, v.origin_mm().z}) + 0.5 * d.x;
  }
  return to_rgb8(render(v, make_preset(scan.preset, v), p).image);
}

struct Case {
  Scan scan;
  Mode mode;
};

std::vector<Case> all_cases() {
  std::vector<Case> c;
  for (const Scan& s : scans())
    for (const Mode& m : modes()) c.push_back({s, m});
  return c;
}

// Steps_from_table's rule: both pictures against a fixed-step render at 0.05 voxels without
// skipping (iso for das_iso, fixed for das), which no gradient table steers.
void expect_as_good_against_reference(const Case& c, const Image8& frozen, const Image8& now) {
  const bool first_hit = c.mode.name == "das_iso";
  const Mode reference{"reference", [first_hit](RenderParams* p) {
                         p->mode = first_hit ? RenderMode::iso : RenderMode::fixed;
                         p->step_voxels = 0.05;
                         p->empty_space_skipping = false;
                       }};
  const GrayImage ref = to_gray(render_case(c.scan, reference, /*exact_gradients=*/true));
  const double before = psnr(ref, to_gray(frozen)), after = psnr(ref, to_gray(now));
  std::printf("  below the floors; against the fine reference: frozen %.2f dB, now %.2f dB\n", before, after);
  EXPECT_GE(after, before - 0.3) << c.scan.name << "_" << c.mode.name;
  EXPECT_GE(ssim(ref, to_gray(now)), ssim(ref, to_gray(frozen)) - 0.002) << c.scan.name << "_" << c.mode.name;
}

class GoldenImage : public ::testing::TestWithParam<Case> {};

TEST_P(GoldenImage, MatchesFrozenRender) {
  const Case& c = GetParam();
  if (!c.scan.file.empty()) {
    DASRAY_REQUIRE_SHARED_DATA(data);
    if (!std::filesystem::exists(data / c.scan.file)) GTEST_SKIP() << c.scan.file << " not found: skipping";
  }
  const std::filesystem::path png = golden_dir() / (c.scan.name + "_" + c.mode.name + ".png");
  const Image8 now = render_case(c.scan, c.mode);
  if (std::getenv("DASRAY_GOLDEN_WRITE") != nullptr) {
    // The frozen pictures always come from the scalar per-ray path, the reference.
    set_packet_core(false);
    write_png(png, render_case(c.scan, c.mode, /*exact_gradients=*/true));
    set_packet_core(true);
    GTEST_SKIP() << "wrote " << png.filename();
  }
  if (const char* dump = std::getenv("DASRAY_GOLDEN_DUMP"))  // a folder: keep today's render to look at
    write_png(std::filesystem::path(dump) / png.filename(), now);
  ASSERT_TRUE(std::filesystem::exists(png)) << png << " missing: run tests/golden/regenerate.sh";
  const Image8 frozen = read_png(png);
  ASSERT_EQ(frozen.width, now.width);
  ASSERT_EQ(frozen.height, now.height);
  if (c.mode.uses_gradient_table) {  // the table the PNGs were frozen with: still bit for bit
    EXPECT_EQ(render_case(c.scan, c.mode, /*exact_gradients=*/true).pixels, frozen.pixels)
        << png.filename() << ": expected bit-identical with the exact gradient table";
  }
  if (frozen.pixels == now.pixels) return;  // bit-identical
  EXPECT_FALSE(c.mode.exact) << png.filename() << ": expected bit-identical";
  const GrayImage a = to_gray(frozen), b = to_gray(now);
  const double db = psnr(a, b), s = ssim(a, b);
  std::printf("%s: not bit-identical; PSNR %.2f dB, SSIM %.5f\n", png.filename().c_str(), db, s);
  if ((db < kMinPsnrDb || s < kMinSsim) && c.mode.steps_from_table)
    return expect_as_good_against_reference(c, frozen, now);
  EXPECT_GE(db, kMinPsnrDb) << png.filename();
  EXPECT_GE(s, kMinSsim) << png.filename();
}

// Skipping never changes a fixed or iso picture (the jumps land on the same lattice samples).
TEST(GoldenImage, SkippingIsExactOnHeadCt) {
  DASRAY_REQUIRE_SHARED_DATA(data);
  const Scan& head = scans()[1];
  if (!std::filesystem::exists(data / head.file)) GTEST_SKIP() << head.file << " not found: skipping";
  for (RenderMode mode : {RenderMode::fixed, RenderMode::iso}) {
    const Mode on{"on", [mode](RenderParams* p) { p->mode = mode; }};
    const Mode off{"off", [mode](RenderParams* p) {
                     p->mode = mode;
                     p->empty_space_skipping = false;
                   }};
    EXPECT_EQ(render_case(head, on).pixels, render_case(head, off).pixels) << "mode " << int(mode);
  }
}

INSTANTIATE_TEST_SUITE_P(AllModes, GoldenImage, ::testing::ValuesIn(all_cases()),
                         [](const ::testing::TestParamInfo<Case>& info) {
                           return info.param.scan.name + "_" + info.param.mode.name;
                         });

}  // namespace
}  // namespace dasray
