// Label maps: colour tables in their real formats, nearest sampling across grids by world
// position, smooth label surfaces in 3D (alone and inside translucent anatomy), slice overlays.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>

#include "dasray/camera.h"
#include "dasray/error.h"
#include "dasray/label_map.h"
#include "dasray/render.h"
#include "dasray/reslice.h"
#include "test_support.h"

namespace dasray {
namespace {

std::filesystem::path write_file(const std::string& name, const std::string& text) {
  const std::filesystem::path p = test::temp_dir() / name;
  std::ofstream(p) << text;
  return p;
}

// What ITK-SNAP writes (Segmentation > Export Label Descriptions).
const char* kItkSnap = R"(################################################
# ITK-SnAP Label Description File
# File format:
# IDX   -R-  -G-  -B-  -A--  VIS MSH  LABEL
# Fields:
#    IDX:   Zero-based index
#    -R-:   Red color component (0..255)
#    -G-:   Green color component (0..255)
#    -B-:   Blue color component (0..255)
#    -A-:   Label transparency (0.00 .. 1.00)
#    VIS:   Label visibility (0 or 1)
#    IDX:   Label mesh visibility (0 or 1)
#  LABEL:   Label description
################################################
    0     0    0    0        0  0  0    "Clear Label"
    1   255    0    0        1  1  1    "Liver"
    2     0  255    0      0.5  1  1    "Left kidney"
    7     0    0  255        1  0  0    "Hidden one"
)";

// What 3D Slicer writes for a colour table node (.ctbl, same as its .txt).
const char* kSlicer = "# Color table file /tmp/GenericColors.ctbl\r\n# 4 values\r\n0 background 0 0 0 0\r\n"
                      "1 tissue 128 174 128 255\r\n2 bone 241 214 145 255\r\n5 vessel 216 101 79 128\r\n";

TEST(LabelColors, ReadsItkSnapLabelDescriptions) {
  const LabelColors c = read_label_colors(write_file("labels.txt", kItkSnap));
  ASSERT_EQ(c.entries().size(), 4u);
  const LabelStyle liver = c.style(1);
  EXPECT_EQ(liver.name, "Liver");
  EXPECT_FLOAT_EQ(liver.r, 1.0f);
  EXPECT_FLOAT_EQ(liver.g, 0.0f);
  EXPECT_FLOAT_EQ(liver.opacity, 1.0f);
  EXPECT_TRUE(liver.visible);
  EXPECT_EQ(c.style(2).name, "Left kidney");
  EXPECT_FLOAT_EQ(c.style(2).opacity, 0.5f);
  EXPECT_FALSE(c.style(7).visible);
  EXPECT_FALSE(c.style(0).visible);
  // A label the table does not list takes the default palette.
  EXPECT_FLOAT_EQ(c.style(4).r, 1.0f);
  EXPECT_FLOAT_EQ(c.style(4).g, 1.0f);
  EXPECT_FLOAT_EQ(c.style(4).b, 0.0f);
}

TEST(LabelColors, ReadsSlicerColourTables) {
  const LabelColors c = read_label_colors(write_file("GenericColors.ctbl", kSlicer));
  ASSERT_EQ(c.entries().size(), 4u);
  EXPECT_EQ(c.style(2).name, "bone");
  EXPECT_NEAR(c.style(2).r, 241 / 255.0, 1e-6);
  EXPECT_NEAR(c.style(2).b, 145 / 255.0, 1e-6);
  EXPECT_NEAR(c.style(5).opacity, 128 / 255.0, 1e-6);
  EXPECT_FALSE(c.style(0).visible);
  EXPECT_TRUE(c.style(1).visible);
}

TEST(LabelColors, BadInputIsOneLineNamingFileLineAndField) {
  struct Case {
    const char* text;
    const char* expect;
  };
  const Case cases[] = {
      {"1 tissue 128 174\n", "fields"},
      {"# ok\n1 tissue 300 0 0 255\n", ":2: R '300'"},
      {"x tissue 1 2 3 4\n", "label 'x'"},
      {"1.5 tissue 1 2 3 4\n", "label '1.5'"},
      {"    1   255    0    0        1  1  1    \"Liver\n", "label name"},
      {"    1   255    0    0        2  1  1    \"Liver\"\n", "A '2'"},
      {"    1   255    0        1  1  1    \"Liver\"\n", "7 numbers"},
      {"# only comments\n\n", "no label lines"},
  };
  for (const Case& c : cases) {
    const auto path = write_file("bad.ctbl", c.text);
    try {
      read_label_colors(path);
      ADD_FAILURE() << "accepted: " << c.text;
    } catch (const Error& e) {
      const std::string m = e.what();
      EXPECT_EQ(e.kind(), ErrorKind::format) << m;
      EXPECT_NE(m.find(c.expect), std::string::npos) << m;
      EXPECT_NE(m.find("bad.ctbl"), std::string::npos) << m;
      EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    }
  }
  EXPECT_THROW(read_label_colors(test::temp_dir() / "missing.ctbl"), Error);
}

// A label volume of `dims` on its own grid: 1 where the voxel centre lies within `radius` mm
// of world point `centre`.
Volume sphere_labels(Dims dims, Vec3 spacing, Vec3 origin, const Mat3& direction, Vec3 centre, double radius) {
  Volume v(dims, ScalarType::uint8, spacing, origin);
  v.set_direction(direction);
  for (std::int64_t k = 0; k < dims.z; ++k)
    for (std::int64_t j = 0; j < dims.y; ++j)
      for (std::int64_t i = 0; i < dims.x; ++i) {
        const Vec3 p = origin + direction * mul(Vec3{double(i), double(j), double(k)}, spacing);
        v.set_value(i, j, k, length(p - centre) <= radius ? 1 : 0);
      }
  v.update_range();
  return v;
}

Vec3 world_of(const Volume& v, std::int64_t i, std::int64_t j, std::int64_t k) {
  return v.origin_mm() + v.direction() * mul(Vec3{double(i), double(j), double(k)}, v.spacing_mm());
}

TEST(LabelGrid, NearestAcrossGridsKeepsTheWorldPosition) {
  // Labels on a fine grid, flipped in x and y (RAS-like voxel order), the scan on a coarse one.
  Mat3 flip;
  flip.m[0][0] = -1, flip.m[1][1] = -1;
  const Vec3 centre{3.2, -4.1, 7.7};
  const double radius = 9;
  const Vec3 label_spacing{0.5, 0.6, 0.8};
  const Volume labels = sphere_labels({64, 60, 50}, label_spacing, {19, 14, -12}, flip, centre, radius);
  Volume scan({20, 18, 16}, ScalarType::int16, {1.3, 1.4, 1.9}, {-10, -18, -8.13});  // no ties between centres
  const Volume on_scan = labels_on_grid(labels, scan);
  ASSERT_EQ(on_scan.dims(), scan.dims());
  // A target voxel is labelled exactly when the label voxel nearest its centre is: its centre
  // lies within half a label voxel (per axis) of a voxel centre inside the sphere.
  const double half_diagonal = 0.5 * length(label_spacing);
  int ones = 0, checked = 0;
  for (std::int64_t k = 0; k < 16; ++k)
    for (std::int64_t j = 0; j < 18; ++j)
      for (std::int64_t i = 0; i < 20; ++i) {
        const Vec3 p = world_of(scan, i, j, k);
        const int l = int(on_scan.value_at(i, j, k));
        EXPECT_EQ(l, label_at_world(labels, p));
        const double d = length(p - centre);
        if (d < radius - half_diagonal) {
          ASSERT_EQ(l, 1) << i << "," << j << "," << k;
        }
        if (d > radius + half_diagonal) {
          ASSERT_EQ(l, 0) << i << "," << j << "," << k;
        }
        ones += l;
        ++checked;
      }
  EXPECT_GT(ones, 50);
  // Outside the label grid's box: 0.
  EXPECT_EQ(label_at_world(labels, {200, 0, 0}), 0);
  // The same grid copies the labels as they are.
  const Volume same = labels_on_grid(labels, labels);
  for (std::int64_t n = 0; n < labels.dims().voxel_count(); ++n)
    ASSERT_EQ(same.data<std::uint16_t>()[n], labels.data<std::uint8_t>()[n]);
}

TEST(LabelGrid, RejectsNonIntegerLabels) {
  Volume v({4, 4, 4}, ScalarType::float32);
  v.set_value(1, 1, 1, 2.5);
  v.update_range();
  EXPECT_THROW(check_label_values(v, "labels.nii"), Error);
  EXPECT_THROW(LabelScene(v, LabelColors{}), Error);
}

// A 48^3 scan (1 mm voxels) with a sphere label of radius 8 mm off the centre.
struct SphereScene {
  Volume scan{Dims{48, 48, 48}, ScalarType::int16};
  Vec3 centre{28, 20, 25};  // world = index here
  double radius = 8;
  Volume labels = sphere_labels({48, 48, 48}, {1, 1, 1}, {0, 0, 0}, Mat3{}, centre, radius);
};

RenderParams label_params(double azimuth, double elevation) {
  RenderParams p;
  p.width = p.height = 96;
  p.camera.orthographic = true;
  p.camera.azimuth_deg = azimuth;
  p.camera.elevation_deg = elevation;
  return p;
}

TEST(LabelRender, SphereLabelIsADiscOfItsColourAtItsPlaceFromThreeViews) {
  const SphereScene s;
  const LabelScene scene(s.labels, LabelColors{});  // default palette: label 1 red
  ASSERT_EQ(scene.surfaces().size(), 1u);
  for (const auto& [az, el] : {std::pair{0.0, 0.0}, {90.0, 0.0}, {30.0, 60.0}}) {
    RenderParams p = label_params(az, el);
    p.labels = &scene;
    const RenderResult r = render(s.scan, transparent_transfer_function(), p);
    const Camera cam = Camera::fit(p.camera, s.scan, p.width, p.height);
    int inside = 0, shading_checked = 0;
    double shading_error = 0;
    for (int y = 0; y < p.height; ++y)
      for (int x = 0; x < p.width; ++x) {
        const Ray ray = cam.ray(x, y);
        const Vec3 to_c = s.centre - ray.origin;
        const double along = dot(to_c, ray.direction);
        const double d = std::sqrt(std::max(0.0, dot(to_c, to_c) - along * along));
        const float* px = &r.image.pixels[(std::size_t(y) * p.width + x) * 4];
        if (d > s.radius + 1.0) {
          ASSERT_EQ(px[3], 0.0f) << "az " << az << " el " << el << " pixel " << x << "," << y;
          continue;
        }
        if (d > s.radius - 1.0) continue;  // the rim: a voxel's worth of either
        ++inside;
        ASSERT_NEAR(px[3], 1.0f, 1e-6) << "az " << az << " pixel " << x << "," << y;
        ASSERT_GT(px[0], px[1] + 0.2f);  // red, lit
        ASSERT_GT(px[0], px[2] + 0.2f);
        // Smooth normals: the headlight shading of a sphere, r = ambient + diffuse n.l + specular.
        if (d < 0.8 * s.radius) {
          const double nl = std::sqrt(1 - (d / s.radius) * (d / s.radius));
          const double expect = std::min(1.0, 0.25 + 0.70 * nl + 0.30 * std::pow(nl, 24));
          shading_error += std::fabs(px[0] - expect);
          ++shading_checked;
          // The depth is the analytic first hit.
          EXPECT_NEAR(r.depth_mm[std::size_t(y) * p.width + x], along - std::sqrt(s.radius * s.radius - d * d), 0.8);
        }
      }
    // The disc's area: pi r^2 in pixels of the fitted orthographic view.
    EXPECT_GT(inside, 100) << "az " << az;
    EXPECT_LT(shading_error / shading_checked, 0.03) << "az " << az << " el " << el;
  }
}

TEST(LabelRender, LabelShowsInsideTranslucentAnatomy) {
  SphereScene s;
  // "Anatomy": a ball of value 100 around the label, faintly opaque.
  for (std::int64_t k = 0; k < 48; ++k)
    for (std::int64_t j = 0; j < 48; ++j)
      for (std::int64_t i = 0; i < 48; ++i)
        s.scan.set_value(i, j, k, length(Vec3{double(i), double(j), double(k)} - s.centre) < 18 ? 100 : 0);
  s.scan.update_range();
  const TransferFunction tissue({{0, {0, 0, 0, 0}}, {50, {0, 0, 0, 0}}, {60, {0.8f, 0.8f, 0.8f, 0.02f}}, {100, {0.8f, 0.8f, 0.8f, 0.02f}}});
  const LabelScene scene(s.labels, LabelColors{});
  RenderParams p = label_params(0, 0);
  const RenderResult alone = render(s.scan, tissue, p);
  p.labels = &scene;
  const RenderResult fused = render(s.scan, tissue, p);
  const Camera cam = Camera::fit(p.camera, s.scan, p.width, p.height);
  // The pixel looking at the label's centre.
  int cx = 0, cy = 0;
  double best = 1e9;
  for (int y = 0; y < p.height; ++y)
    for (int x = 0; x < p.width; ++x) {
      const Ray ray = cam.ray(x, y);
      const Vec3 to_c = s.centre - ray.origin;
      const double along = dot(to_c, ray.direction), d2 = dot(to_c, to_c) - along * along;
      if (d2 < best) best = d2, cx = x, cy = y;
    }
  const float* a = &alone.image.pixels[(std::size_t(cy) * p.width + cx) * 4];
  const float* f = &fused.image.pixels[(std::size_t(cy) * p.width + cx) * 4];
  EXPECT_GT(a[3], 0.05f);          // the tissue in front is visible
  EXPECT_LT(a[3], 0.9f);           // and translucent
  EXPECT_NEAR(a[0], a[1], 1e-5f);  // grey
  EXPECT_GT(f[0], f[1] + 0.2f);    // the label shows through it, red
  EXPECT_GT(f[3], 0.99f);          // opaque behind the tissue
  EXPECT_LT(f[0], 1.0f - 0.5f * a[3] + 0.31f);  // dimmed by the tissue in front
  // Far from the label the image is the scan's alone.
  const std::size_t corner = (std::size_t(p.height / 2) * p.width + 3) * 4;
  for (int c = 0; c < 4; ++c) EXPECT_FLOAT_EQ(fused.image.pixels[corner + c], alone.image.pixels[corner + c]);
}

TEST(LabelRender, HiddenAndTranslucentLabelsAndBadRequests) {
  const SphereScene s;
  LabelColors colours;
  LabelStyle hidden = default_label_style(1);
  hidden.visible = false;
  colours.set(hidden);
  EXPECT_TRUE(LabelScene(s.labels, colours).empty());
  LabelStyle half = default_label_style(1);
  half.opacity = 0.5f;
  colours.set(half);
  const LabelScene scene(s.labels, colours);
  RenderParams p = label_params(0, 0);
  p.labels = &scene;
  const RenderResult r = render(s.scan, transparent_transfer_function(), p);
  // Through the centre the ray crosses the shell twice: 1 - 0.5^2.
  float max_alpha = 0;
  for (std::size_t i = 3; i < r.image.pixels.size(); i += 4) max_alpha = std::max(max_alpha, r.image.pixels[i]);
  EXPECT_NEAR(max_alpha, 0.75f, 1e-4f);
  // Labels on another grid, or in a mode that does not draw them: one clear error.
  Volume other({40, 48, 48}, ScalarType::int16);
  EXPECT_THROW(render(other, transparent_transfer_function(), p), Error);
  p.mode = RenderMode::mip;
  EXPECT_THROW(render(s.scan, transparent_transfer_function(), p), Error);
}

TEST(LabelSlice, OverlayFillsAndOutlinesAtTheWorldPosition) {
  Volume scan({30, 30, 10}, ScalarType::int16, {1, 1, 2}, {-15, -15, 0});
  for (std::int64_t n = 0; n < scan.dims().voxel_count(); ++n) scan.data<std::int16_t>()[n] = 100;
  scan.update_range();
  // Labels on a finer grid of their own: a 10 x 6 mm rectangle at L in [-2, 8), P in [-3, 3).
  Volume labels({80, 80, 20}, ScalarType::uint8, {0.5, 0.5, 1}, {-20, -20, 0});
  for (std::int64_t k = 0; k < 20; ++k)
    for (std::int64_t j = 0; j < 80; ++j)
      for (std::int64_t i = 0; i < 80; ++i) {
        const Vec3 p = world_of(labels, i, j, k);
        labels.set_value(i, j, k, p.x >= -2 && p.x < 8 && p.y >= -3 && p.y < 3 ? 2 : 0);
      }
  labels.update_range();
  const SlicePlane plane = make_plane(SliceOrientation::axial, 8.0);
  const SliceImage slice = reslice(scan, plane);
  const Image8 grey = window_level(slice, 200, 100);  // 100 -> grey 128
  const Image8 out = overlay_labels(grey, slice, labels, LabelColors{}, 0.4);
  ASSERT_EQ(out.channels, 3);
  int fill = 0, outline = 0, plain = 0;
  for (int r = 0; r < out.height; ++r)
    for (int c = 0; c < out.width; ++c) {
      const Vec3 p = slice.origin_mm + slice.right * (c * slice.pixel_mm) + slice.down * (r * slice.pixel_mm);
      const bool in = p.x >= -2 && p.x < 8 && p.y >= -3 && p.y < 3;
      const bool deep = p.x >= 0 && p.x < 6 && p.y >= -1 && p.y < 1;
      const int g = out.at(c, r, 1), red = out.at(c, r, 0);  // label 2: green
      if (!in) {
        ASSERT_EQ(g, 128) << c << "," << r;
        ASSERT_EQ(red, 128);
        ++plain;
      } else if (deep) {
        ASSERT_EQ(g, std::lround(0.6 * 128 + 0.4 * 255)) << c << "," << r;
        ASSERT_EQ(red, std::lround(0.6 * 128));
        ++fill;
      } else if (g == 255 && red == 0) {
        ++outline;
      }
    }
  EXPECT_GT(fill, 5);
  EXPECT_GE(outline, 2 * (10 + 6) - 4);
  EXPECT_GT(plain, 500);
}

}  // namespace
}  // namespace dasray
